"""The pictures of ``lfcs report``: one PNG (bytes) per :class:`~lfcs.report.model.FigureSpec`.

Heatmaps reuse the audit heatmap's drawing (:func:`lfcs.io.figures.audit.draw_cells`),
the map faces :func:`lfcs.io.figures.maps.draw_faces`, the error over time
:func:`lfcs.io.figures.runs.draw_error`; a sign-off is drawn as lines of error
against crowd density.  ``dpi`` sets the size (the report lowers it to stay
under its size limit).  Text from input files (room names)
is drawn literally: mathtext ``$`` is escaped.
"""

from __future__ import annotations

import math

import numpy as np

from lfcs.io.figures import png_bytes, pyplot

__all__ = ["figure_png", "MAX_PIXELS_PER_SIDE"]

#: A heatmap's cell image is coarsened to at most this many pixels per side.
MAX_PIXELS_PER_SIDE = 1500

_CLASS_COLOURS = ("#d62728", "#ff9f1c", "#2ca02c")  # blind, degenerate, observable


def _plain(text: str, width: int = 40) -> str:
    """Input text as a literal matplotlib label (no mathtext), shortened."""
    text = str(text) if len(str(text)) <= width else str(text)[:width - 1] + "…"
    return text.replace("\\", "\\\\").replace("$", r"\$")


def _pitch(cells, resolution: float) -> float:
    """The image pitch: the cell pitch, coarser when the cells span too many pixels."""
    if not len(cells):
        return resolution
    side = float((cells.max(axis=0) - cells.min(axis=0)).max())
    return max(resolution, side / MAX_PIXELS_PER_SIDE)


def _frame(ax, data, extent) -> None:
    from lfcs.io.figures.maps import draw_faces

    segs = data["segments"]
    if len(segs):
        draw_faces(ax, segs, "0.1", data["transparent"], linewidth=0.9)
    pts = [segs.reshape(-1, 2)] if len(segs) else []
    if extent is not None:
        pts.append(np.array([[extent[0], extent[2]], [extent[1], extent[3]]]))
    if pts:
        allp = np.concatenate(pts)
        pad = 2 * data["resolution"]
        ax.set_xlim(allp[:, 0].min() - pad, allp[:, 0].max() + pad)
        ax.set_ylim(allp[:, 1].min() - pad, allp[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def _heatmap(fig, ax, data) -> None:
    from matplotlib.collections import LineCollection

    from lfcs.io.figures.audit import draw_cells

    cells = data["cells"]
    extent = None
    if len(cells):
        lam = np.nan_to_num(data["min_eigenvalue"], nan=1.0)
        extent = draw_cells(fig, ax, cells, lam, data["weak_direction"], data["klass"],
                            _pitch(cells, data["resolution"]), 1.0, LineCollection)
    _frame(ax, data, extent)


def _zones(fig, ax, data) -> None:
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    from lfcs.io.figures.audit import cell_image

    cells = data["cells"]
    extent = None
    if len(cells):
        image, extent = cell_image(cells, data["klass"].astype(float),
                                   _pitch(cells, data["resolution"]))
        ax.imshow(image, origin="lower", extent=extent, cmap=ListedColormap(_CLASS_COLOURS),
                  vmin=-0.5, vmax=2.5, interpolation="nearest")
    _frame(ax, data, extent)
    ax.legend(handles=[Patch(color=c, label=n) for c, n in zip(
        _CLASS_COLOURS, ("blind", "degenerate", "observable"))], loc="upper left",
        bbox_to_anchor=(1.01, 1.0), fontsize=8)


def _rooms(fig, ax, data) -> None:
    names, heights = data["names"], data["heights"]
    y = np.arange(len(names))
    width = 0.8 / max(len(heights), 1)
    for k, (h, fractions) in enumerate(zip(heights, data["fractions"])):
        values = [100 * f if f is not None else 0.0 for f in fractions]
        ax.barh(y + (k - (len(heights) - 1) / 2) * width, values, height=width,
                label=f"{h:g} m")
    ax.set_yticks(y, [_plain(n) for n in names], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlim(0, 100)
    ax.set_xlabel("observable cells (%)")
    ax.legend(loc="lower right", fontsize=8)


def _error(fig, ax, data) -> None:
    from lfcs.io.figures.runs import draw_error

    series = data["series"]
    t0 = min(float(ts[0]) for ts, _ in series.values())
    draw_error(ax, series, t0)


def _scores(fig, ax, data) -> None:
    labels = [_plain(n, 30) for n in data["labels"]]
    y = np.arange(len(labels))
    shown = [(key, name) for key, name in (("ate", "ATE RMSE"), ("relation", "mean relation "
                                                                            "error"))
             if any(v is not None for v in data[key])]
    width = 0.8 / max(len(shown), 1)
    for k, (key, name) in enumerate(shown):
        values = [np.nan if v is None else v for v in data[key]]
        ax.barh(y + (k - (len(shown) - 1) / 2) * width, values, height=width, label=name)
    ax.set_yticks(y, labels, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("translational error (m)")
    ax.legend(loc="lower right", fontsize=8)


def _track(fig, ax, data) -> None:
    t = data["t"] - data["t"][0]
    if data["matched"] is not None:  # behind the std trace, on its own axis
        twin = ax.twinx()
        twin.plot(t, data["matched"], lw=0.5, color="tab:green", alpha=0.45)
        twin.set_ylabel("lines matched", color="tab:green")
        ax.set_zorder(twin.get_zorder() + 1)
        ax.patch.set_visible(False)
    if data["std"] is not None:
        std = data["std"]
        ax.plot(t, std, lw=0.8, color="tab:purple", label="position std (m)")
        ax.set_ylabel("position std (m)")
        finite = std[np.isfinite(std) & (std > 0)]
        if len(finite) and finite.max() > 20 * np.median(finite):  # a spike: log scale
            ax.set_yscale("log")
    if np.any(data["lost"]):
        ax.plot(t[data["lost"]], np.zeros(int(np.sum(data["lost"]))), "|", color="tab:red",
                label="scans not tracked")
    ax.set_xlabel("time since the first scan (s)")
    ax.legend(loc="upper left", fontsize=8)


def _route(fig, ax, data) -> None:
    """The trajectory over the map's faces, coloured by position std (cm); lost in red."""
    xy, lost = data["cells"], np.asarray(data["lost"], bool)
    if data["std_cm"] is not None:
        shown = ax.scatter(xy[:, 0], xy[:, 1], c=data["std_cm"], s=3, cmap="viridis", zorder=3)
        fig.colorbar(shown, ax=ax, label="position std (cm), the filter's own", shrink=0.8)
    else:
        ax.plot(xy[:, 0], xy[:, 1], lw=0.8, color="tab:purple", zorder=3)
    if lost.any():
        ax.plot(xy[lost, 0], xy[lost, 1], "x", ms=3, color="tab:red", zorder=4,
                label="lost or unconfirmed scans")
        ax.legend(loc="upper left", bbox_to_anchor=(1.25, 1.0), fontsize=8)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    _frame(ax, data, (lo[0], hi[0], lo[1], hi[1]))


def _signoff(fig, ax, data) -> None:
    """Mean position error against crowd density, a line per height; off and lost marked."""
    ys = []
    for line in data["lines"]:
        x, y = np.asarray(line["density"], float), np.asarray(line["mean"], float)
        colour = f"C{len(ys) % 10}"
        ax.plot(x, y, "o-", ms=4, lw=1.2, color=colour, label=f"{line['height']:g} m")
        off, lost = np.asarray(line["off"], bool), np.asarray(line["lost"], bool)
        if off.any():
            ax.plot(x[off], y[off], "o", ms=11, mfc="none", mec="tab:red", mew=1.5)
        if lost.any():
            ax.plot(x[lost], y[lost], "x", ms=9, color="black", mew=1.5)
        ys.append(y)
    if any(np.any(line["off"]) for line in data["lines"]):
        ax.plot([], [], "o", ms=11, mfc="none", mec="tab:red", mew=1.5,
                label=f"off > {data['threshold']:g} m")
    if any(np.any(line["lost"]) for line in data["lines"]):
        ax.plot([], [], "x", ms=9, color="black", mew=1.5, label="lost")
    finite = np.concatenate(ys) if ys else np.zeros(0)
    finite = finite[np.isfinite(finite) & (finite > 0)]
    if len(finite) and finite.max() > 20 * finite.min():  # errors over decades: log scale
        ax.set_yscale("log")
    else:
        ax.set_ylim(bottom=0)
    ax.set_xlabel("people per 100 m² of free space")
    ax.set_ylabel("mean position error (m)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, title="laser height")


def _plan_size(data) -> tuple:
    """Figure size (inches) of a plan picture: 10 wide, as tall as the plan's aspect needs."""
    pts = [data["cells"]] + ([data["segments"].reshape(-1, 2)] if len(data["segments"]) else [])
    pts = np.concatenate(pts) if sum(len(p) for p in pts) else np.zeros((1, 2))
    dx, dy = np.ptp(pts, axis=0) + 1e-9
    return (10, float(np.clip(1.2 + 7.6 * dy / dx, 3.0, 9.0)))


def _rooms_size(data) -> tuple:
    """The rooms chart grows with the rooms."""
    return (10, min(2.0 + 0.22 * len(data["names"]) * len(data["heights"]), 60))


_DRAW = {"heatmap": (_heatmap, _plan_size), "zones": (_zones, _plan_size),
         "rooms": (_rooms, _rooms_size), "error": (_error, lambda _: (10, 3.6)),
         "track": (_track, lambda _: (10, 3.6)), "route": (_route, _plan_size), "signoff": (_signoff, lambda _: (10, 3.6)),
         "scores": (_scores, lambda d: (10, min(1.8 + 0.35 * len(d["labels"]), 40)))}


def figure_png(spec, dpi: float = 90) -> bytes:
    """The PNG of one figure.

    Parameters
    ----------
    spec : FigureSpec
    dpi : float
        Dots per inch (a 10-inch-wide figure is ``10 * dpi`` pixels wide).

    Returns
    -------
    bytes
    """
    draw, size = _DRAW[spec.kind]
    fig, ax = pyplot().subplots(figsize=size(spec.data), dpi=dpi)
    try:
        draw(fig, ax, spec.data)
        fig.tight_layout()
    except BaseException:
        pyplot().close(fig)
        raise
    return png_bytes(fig, dpi=max(10, math.floor(dpi)), metadata={"Software": None})
