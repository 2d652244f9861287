"""Pictures of ``lfcs paper experiments``: Fig. 8 (still robot, error over time, every run)
and the Table 1 band (Upsilon and the lines per scan over crowd x clutter, heatmaps)."""

from __future__ import annotations

import numpy as np

from lfcs.io.figures import pyplot, save_figure

__all__ = ["write_fig8_png", "write_band_png", "write_features_band_png"]

_CASES = (("lfcs", "tab:blue"), ("not_lfcs", "tab:red"))


def write_fig8_png(path, fig8: dict) -> None:
    """Left: every run's xy |error| (m, log scale) over time and the 1 cm threshold, LFCS
    vs not; right three: mean ± std over seeds of |error| x, y (m) and theta (rad)."""
    fig, axes = pyplot().subplots(1, 4, figsize=(17, 4), dpi=100)
    for key, colour in _CASES:
        for k, run in enumerate(fig8[key]["runs"]):
            xy = np.maximum(np.asarray(run["xy_m"]), 1e-5)
            t = np.arange(xy.size) / fig8["rate_hz"]
            axes[0].semilogy(t, xy, color=colour, lw=0.8, alpha=0.7,
                             label=key.replace("_", " ").upper() if k == 0 else None)
        mean, std = np.asarray(fig8[key]["mean"]), np.asarray(fig8[key]["std"])
        t = np.arange(mean.shape[0]) / fig8["rate_hz"]
        for k, (ax, name) in enumerate(zip(axes[1:], ("x [m]", "y [m]", "theta [rad]"))):
            ax.plot(t, mean[:, k], color=colour, label=key.replace("_", " ").upper())
            ax.fill_between(t, mean[:, k] - std[:, k], mean[:, k] + std[:, k], color=colour,
                            alpha=0.2)
            ax.set_xlabel("t [s]")
            ax.set_ylabel(f"|error| {name} (mean ± std)")
    axes[0].axhline(fig8["threshold_m"], color="k", ls="--", lw=0.8)
    axes[0].set_xlabel("t [s]")
    axes[0].set_ylabel("|error| xy [m], every run")
    axes[0].legend()
    fig.suptitle(f"still robot, 40 x 40 m room, {fig8['lfcs']['seeds']} seeds")
    fig.tight_layout()
    save_figure(fig, path, metadata=True)


def _heatmap(fig, ax, band, pick, vmax: float, digits: int) -> None:
    """One heatmap of ``band``'s cells (rows: people, columns: clutter per 100 m²):
    ``pick(cell)`` -> an interval dict ``{"mean", "low", "high"}`` or ``None``."""
    people, clutter = band["people_per_100m2"], band["clutter_per_100m2"]
    grid = np.full((len(people), len(clutter)), np.nan)
    for cell in band["cells"]:
        v = pick(cell)
        if v is None or v["mean"] is None:
            continue
        i, j = people.index(cell["people_per_100m2"]), clutter.index(cell["clutter_per_100m2"])
        grid[i, j] = v["mean"]
        ci = "" if v["low"] is None else f"\n[{v['low']:.{digits}f}, {v['high']:.{digits}f}]"
        ax.text(j, i, f"{grid[i, j]:.{digits}f}{ci}", ha="center", va="center", fontsize=8,
                color="w")
    im = ax.imshow(grid, origin="lower", cmap="viridis", vmin=0, vmax=vmax)
    ax.set_xticks(range(len(clutter)), [f"{c:g}" for c in clutter])
    ax.set_yticks(range(len(people)), [f"{p:g}" for p in people])
    ax.set_xlabel("clutter boxes / 100 m²")
    ax.set_ylabel("people / 100 m²")
    fig.colorbar(im, ax=ax)


def write_band_png(path, band: dict) -> None:
    """Heatmaps of the mean Upsilon top/bottom and top/mid (rows: people, columns:
    clutter per 100 m²), each cell annotated with its mean and interval."""
    fig, axes = pyplot().subplots(1, 2, figsize=(11, 4.5), dpi=100)
    for ax, name in zip(axes, ("top_bottom", "top_mid")):
        _heatmap(fig, ax, band, lambda cell: cell[name], 1.2, 2)
        ax.set_title(f"Υ {name.replace('_', '/')} (paper {band['paper'][name]['mean']:.2f})")
    fig.suptitle(f"Table 1 rooms: mean over seeds, {band['interval']}")
    fig.tight_layout()
    save_figure(fig, path, metadata=True)


def write_features_band_png(path, band: dict) -> None:
    """Heatmaps of the mean lines matched per scan at the top (LFCS) and bottom views
    (rows: people, columns: clutter per 100 m²), each cell annotated with its mean and
    interval, the paper's values in the titles."""
    fig, axes = pyplot().subplots(1, 2, figsize=(11, 4.5), dpi=100)
    for ax, view in zip(axes, ("top", "bottom")):
        _heatmap(fig, ax, band, lambda cell: cell.get(view, {}).get("matched"), 20.0, 1)
        lo, hi = band["paper"][view]
        ax.set_title(f"lines matched per scan, {view} {band['heights_m'][view]:g} m "
                     f"(paper {lo}-{hi})")
    fig.suptitle(f"Table 1 rooms, still robot: mean over seeds, {band['interval']}")
    fig.tight_layout()
    save_figure(fig, path, metadata=True)
