"""The trajectory picture of ``lfcs run --png``."""

from __future__ import annotations

import math

import numpy as np

from lfcs.io.figures import draw_map, pyplot, save_figure

__all__ = ["write_trajectory_png"]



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
