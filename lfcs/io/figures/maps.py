"""Drawing a :class:`~lfcs.linemap.LineMap` on a matplotlib axes.

:func:`draw_map` draws every face as a segment, optionally with a short tick
along its free-space normal, coloured by layer or by height interval.  It
only draws on the axes it is given (no figure, no file): the CLI
(``lfcs render``), the audit heatmap and the run trajectory picture compose
it with their own layers.  Import matplotlib lazily in callers that must
stay fast; this module imports it at call time.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["MapArtists", "draw_map", "draw_faces", "layer_colors", "height_values", "COLOR_BY",
           "write_map_picture", "write_map_track_png"]

#: Accepted values of ``color_by``.
COLOR_BY = ("layer", "height")

_LAYER_CMAP = "tab10"
_HEIGHT_CMAP = "viridis"


@dataclass
class MapArtists:
    """What :func:`draw_map` added to the axes.

    Attributes
    ----------
    segments : matplotlib.collections.LineCollection
        The opaque faces.
    glass : matplotlib.collections.LineCollection or None
        The transparent faces (dashed), if any.
    normals : matplotlib.quiver.Quiver or None
        The free-space normal ticks, if drawn.
    legend : list of (str, colour)
        Layer name -> colour (``color_by="layer"``), for a legend.
    mappable : matplotlib.cm.ScalarMappable or None
        The height colour scale (``color_by="height"``), for a colourbar.
    """

    segments: object
    glass: object
    normals: object
    legend: list
    mappable: object


def layer_colors(layers):
    """Colour of each line's layer: one colour per distinct layer (sorted).

    Parameters
    ----------
    layers : array_like of str, shape (N,)

    Returns
    -------
    colors : ndarray, shape (N, 4)
        RGBA per line.
    legend : list of (str, tuple)
        ``(layer, rgba)`` in sorted layer order.
    """
    from matplotlib import colormaps

    layers = np.asarray(layers, dtype=str)
    names, index = np.unique(layers, return_inverse=True)
    cmap = colormaps[_LAYER_CMAP]
    palette = cmap(np.arange(len(names)) % cmap.N)
    return palette[index].reshape(-1, 4), [(str(n), tuple(palette[i])) for i, n in enumerate(names)]


def height_values(z):
    """The height each line is coloured by: its top ``z_max``, metres.

    Unbounded tops (``+inf``) take the largest finite height (or 0 if none)
    so the colour scale stays finite.

    Parameters
    ----------
    z : array_like, shape (N, 2)

    Returns
    -------
    ndarray, shape (N,)
    """
    top = np.asarray(z, float).reshape(-1, 2)[:, 1].copy()
    finite = np.isfinite(top)
    fill = top[finite].max() if finite.any() else 0.0
    top[~finite] = fill
    return top


def _normal_ticks(ax, linemap, scale):
    mid = 0.5 * (linemap.start + linemap.end)
    lengths = linemap.lengths  # a property computing the lengths on each access
    length = scale * np.minimum(lengths, np.median(lengths) if len(linemap) else 1)
    vec = linemap.normal * np.clip(length, 1e-9, None)[:, None]
    return ax.quiver(mid[:, 0], mid[:, 1], vec[:, 0], vec[:, 1], angles="xy",
                     scale_units="xy", scale=1.0, width=0.002, color="0.35", zorder=3)


def _line_colors(linemap, color_by):
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    if color_by == "layer":
        colors, legend = layer_colors(linemap.layer)
        return colors, legend, None
    top = height_values(linemap.z)
    lo, hi = (float(top.min()), float(top.max())) if len(top) else (0.0, 1.0)
    norm = Normalize(lo, hi if hi > lo else lo + 1.0)
    mappable = ScalarMappable(norm=norm, cmap=colormaps[_HEIGHT_CMAP])
    return mappable.to_rgba(top), [], mappable


def draw_faces(ax, segments, colors, transparent, *, linewidth: float = 1.2):
    """Draw faces as segments on ``ax``: opaque ones solid, transparent (glass) ones dashed.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    segments : array_like, shape (N, 2, 2)
        End points, metres.
    colors : colour or array_like of colours, shape (N, 4)
    transparent : array_like of bool, shape (N,)
    linewidth : float
        Points.

    Returns
    -------
    (LineCollection, LineCollection or None)
        The opaque faces and the glass faces (``None`` when there are none).
    """
    from matplotlib.collections import LineCollection
    from matplotlib.colors import to_rgba_array

    segs = np.asarray(segments, float).reshape(-1, 2, 2)
    colors = to_rgba_array(colors)
    if len(colors) == 1:
        colors = np.repeat(colors, len(segs), axis=0)
    glass_mask = np.asarray(transparent, bool).reshape(-1)
    opaque = LineCollection(segs[~glass_mask], colors=colors[~glass_mask],
                            linewidths=linewidth, zorder=2)
    ax.add_collection(opaque)
    glass = None
    if glass_mask.any():
        glass = LineCollection(segs[glass_mask], colors=colors[glass_mask],
                               linewidths=linewidth, linestyles="--", zorder=2)
        ax.add_collection(glass)
    return opaque, glass


def draw_map(ax, linemap, *, color_by: str = "layer", normals: bool = True,
             normal_scale: float = 0.15, linewidth: float = 1.2) -> MapArtists:
    """Draw a line map's faces on ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Target axes; its aspect is set equal and limits fit the map.
    linemap : LineMap
        The map (metres).  Select a height first with ``LineMap.at_height``.
    color_by : {"layer", "height"}
        Colour faces by their layer or by their top height ``z_max``.
    normals : bool
        Draw a tick from each face's midpoint along its free-space normal.
    normal_scale : float
        Tick length as a fraction of the face length (capped at the median
        face length).
    linewidth : float
        Line width, points.

    Returns
    -------
    MapArtists
    """
    if color_by not in COLOR_BY:
        raise ValueError(f"color_by must be one of {COLOR_BY}, not {color_by!r}")
    colors, legend, mappable = _line_colors(linemap, color_by)
    segs = np.stack([linemap.start, linemap.end], axis=1) if len(linemap) else np.zeros((0, 2, 2))
    opaque, glass = draw_faces(ax, segs, colors, linemap.transparent, linewidth=linewidth)
    ticks = _normal_ticks(ax, linemap, normal_scale) if normals and len(linemap) else None
    ax.set_aspect("equal")
    if len(linemap):
        xmin, ymin, xmax, ymax = linemap.extents()
        pad = 0.03 * max(xmax - xmin, ymax - ymin, 1e-3)
        ax.set_xlim(xmin - pad, xmax + pad)
        ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    return MapArtists(opaque, glass, ticks, legend, mappable)


def write_map_picture(linemap, output, fmt, color_by, normals, dpi, map_path, height):
    """``lfcs render``'s picture of ``linemap`` (``fmt``: png, svg or pdf), atomically."""
    from lfcs.io.figures import pyplot, save_figure

    fig, ax = pyplot().subplots(figsize=(10, 7))
    art = draw_map(ax, linemap, color_by=color_by, normals=normals)
    if art.legend:
        from matplotlib.lines import Line2D

        handles = [Line2D([], [], color=c, label=name) for name, c in art.legend[:20]]
        ax.legend(handles=handles, fontsize=7, loc="upper right", framealpha=0.8)
    if art.mappable is not None:
        fig.colorbar(art.mappable, ax=ax, label="top height z_max [m]")
    title = f"{Path(map_path).name}: {len(linemap)} lines"
    ax.set_title(title + (f" at {height:g} m" if height is not None else ""))
    fig.tight_layout()
    save_figure(fig, output, fmt, dpi=dpi, metadata=True)


def write_map_track_png(path, linemap, track) -> None:
    """``lfcs build-map --png``: the map with its normals and, when refined, the trajectory."""
    from lfcs.io.figures import pyplot, save_figure

    fig, ax = pyplot().subplots(figsize=(9, 9), dpi=110)
    try:
        draw_map(ax, linemap, normals=True)
        if track is not None:
            ax.plot(track[:, 0], track[:, 1], color="tab:red", lw=0.5, label="refined trajectory")
            ax.legend(loc="upper right")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(f"lfcs build-map: {len(linemap)} faces")
    finally:
        save_figure(fig, path)
