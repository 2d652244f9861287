"""The trajectory picture of ``lfcs run --png``."""

from __future__ import annotations

import math

import numpy as np

from lfcs.io.figures import pyplot, save_figure
from lfcs.io.figures.maps import draw_map

__all__ = ["write_trajectory_png", "write_error_png", "draw_error"]



def write_trajectory_png(png_path, linemap, track, every: int = 25):
    """Trajectory and 3-sigma position ellipses over the map, to PNG (atomically)."""
    from matplotlib.patches import Ellipse

    fig, ax = pyplot().subplots(figsize=(8, 8), dpi=100)
    try:
        draw_map(ax, linemap, normals=False)
        if track:
            xy = np.array([(x, y) for x, y, _ in track])
            ax.plot(xy[:, 0], xy[:, 1], color="black", lw=1.2, label="EKF trajectory")
            for x, y, cov in track[::every]:
                vals, vecs = np.linalg.eigh(cov)
                ang = math.degrees(math.atan2(vecs[1, 1], vecs[0, 1]))
                w, h = 6 * np.sqrt(np.maximum(vals[::-1], 0))
                ax.add_patch(Ellipse((x, y), w, h, angle=ang, fill=False, color="tab:purple", lw=0.6))
            ax.legend(loc="upper right")
        ax.set_aspect("equal")
        ax.autoscale()
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title("lfcs run: trajectory and 3-sigma position ellipses")
    finally:
        save_figure(fig, png_path)


def draw_error(ax, series: dict, t0: float, lost_t=None) -> None:
    """Relation and absolute errors over time on ``ax``, lost scans marked.

    The error axis is linear (metres) up to 0.1 m, symmetric-log (linear below
    1 cm) when a larger error is drawn.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    series : dict
        ``"relations"`` and/or ``"absolute"`` -> ``(t, error)`` arrays (s, m).
    t0 : float
        Time origin of the axis, seconds.
    lost_t : array_like, optional
        Times of the scans not tracked (lost or unconfirmed), seconds.
    """
    if "relations" in series:
        ts, e = series["relations"]
        ax.plot(np.asarray(ts) - t0, e, ".", ms=3, label="relation translational error (at t1)")
    if "absolute" in series:
        ts, e = series["absolute"]
        ax.plot(np.asarray(ts) - t0, e, "-", lw=0.8, label="absolute error after alignment")
    if lost_t is not None and len(lost_t):
        lost_t = np.asarray(lost_t) - t0
        ax.plot(lost_t, np.zeros_like(lost_t), "|", color="tab:red",
                label="scans not tracked")
    largest = max((float(np.max(e)) for _, e in series.values() if len(e)), default=0.0)
    if largest > 0.1:  # metres: a log scale above 1 cm once errors span decades
        ax.set_yscale("symlog", linthresh=0.01)
    ax.set_xlabel("time since the first scan (s)")
    ax.set_ylabel("error (m)")
    ax.legend(loc="upper left", fontsize=8)


def write_error_png(path, series, tr) -> None:
    """``lfcs evaluate --png``: relation and absolute errors over time, the scans not tracked
    (lost or unconfirmed) marked."""
    fig, ax = pyplot().subplots(figsize=(10, 4), dpi=110)
    try:
        lost_t = tr["t"][tr["status"] != "tracking"] if "status" in tr else None
        draw_error(ax, series, float(tr["t"][0]), lost_t)
        ax.set_title("lfcs evaluate: error over time")
        fig.tight_layout()
    finally:
        save_figure(fig, path)
