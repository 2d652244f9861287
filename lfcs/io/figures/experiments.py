"""Pictures of ``lfcs paper experiments``: Fig. 8 (still robot, error over time)."""

from __future__ import annotations

import numpy as np

from lfcs.io.figures import pyplot, save_figure

__all__ = ["write_fig8_png"]


def write_fig8_png(path, fig8: dict) -> None:
    """Mean ± std over seeds of |error| x, y (m) and theta (rad) over time, LFCS vs not."""
    fig, axes = pyplot().subplots(1, 3, figsize=(13, 4), dpi=100)
    for key, colour in (("lfcs", "tab:blue"), ("not_lfcs", "tab:red")):
        mean, std = np.asarray(fig8[key]["mean"]), np.asarray(fig8[key]["std"])
        t = np.arange(mean.shape[0]) / fig8["rate_hz"]
        for k, (ax, name) in enumerate(zip(axes, ("x [m]", "y [m]", "theta [rad]"))):
            ax.plot(t, mean[:, k], color=colour, label=key.replace("_", " ").upper())
            ax.fill_between(t, mean[:, k] - std[:, k], mean[:, k] + std[:, k], color=colour,
                            alpha=0.2)
            ax.set_xlabel("t [s]")
            ax.set_ylabel(f"|error| {name}")
    axes[0].legend()
    fig.suptitle(f"still robot, 40 x 40 m room, {fig8['lfcs']['seeds']} seeds (mean ± std)")
    fig.tight_layout()
    save_figure(fig, path, metadata=True)
