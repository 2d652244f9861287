"""Pictures of ``lfcs paper experiments``: Fig. 8 (still robot, error over time, every run)
and the Table 1 band (Upsilon over crowd x clutter, a heatmap)."""

from __future__ import annotations

import numpy as np

from lfcs.io.figures import pyplot, save_figure

__all__ = ["write_fig8_png", "write_band_png"]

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


def write_band_png(path, band: dict) -> None:
    """Heatmaps of the mean Upsilon top/bottom and top/mid (rows: people, columns:
    clutter per 100 m²), each cell annotated with its mean and interval."""
    people, clutter = band["people_per_100m2"], band["clutter_per_100m2"]
    fig, axes = pyplot().subplots(1, 2, figsize=(11, 4.5), dpi=100)
    for ax, name in zip(axes, ("top_bottom", "top_mid")):
        grid = np.full((len(people), len(clutter)), np.nan)
        for cell in band["cells"]:
            i, j = people.index(cell["people_per_100m2"]), clutter.index(cell["clutter_per_100m2"])
            v = cell[name]
            grid[i, j] = np.nan if v["mean"] is None else v["mean"]
            ci = "" if v["low"] is None else f"\n[{v['low']:.2f}, {v['high']:.2f}]"
            ax.text(j, i, f"{grid[i, j]:.2f}{ci}", ha="center", va="center", fontsize=8, color="w")
        im = ax.imshow(grid, origin="lower", cmap="viridis", vmin=0, vmax=1.2)
        ax.set_xticks(range(len(clutter)), [f"{c:g}" for c in clutter])
        ax.set_yticks(range(len(people)), [f"{p:g}" for p in people])
        ax.set_xlabel("clutter boxes / 100 m²")
        ax.set_ylabel("people / 100 m²")
        ax.set_title(f"Υ {name.replace('_', '/')} (paper {band['paper'][name]['mean']:.2f})")
        fig.colorbar(im, ax=ax)
    fig.suptitle(f"Table 1 rooms: mean over seeds, {band['interval']}")
    fig.tight_layout()
    save_figure(fig, path, metadata=True)
