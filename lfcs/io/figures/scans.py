"""Pictures of scans: lines with their 2-sigma bands (``lfcs extract --png``) and the
unevenness U over time (``lfcs unevenness --png``)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from lfcs.io.figures import png_bytes, pyplot, save_figure
from lfcs.noise import covariance_ellipse

__all__ = ["scan_lines_png", "write_unevenness_png"]



def _band(lines, k, gain, samples=24):
    """Polygon (m, 2) of the 2-sigma band of line ``k`` along its segment, widened ``gain`` x."""
    outer, inner = lines.select(np.arange(len(lines)) == k).band(2.0, samples, gain)
    return np.vstack([outer[0], inner[0][::-1]])


def _ellipse(R, sigmas=2.0, samples=64):
    """Points (samples, 2) of the ``sigmas`` ellipse of a 2x2 covariance, centred at 0."""
    return covariance_ellipse(R, sigmas, samples)


def scan_lines_png(scan, lines, t: float, index: int) -> bytes:
    """PNG bytes of one scan: points and lines with their 2-sigma bands (left), the 2-sigma
    ellipses of ``(rho, alpha)`` in mm and mrad (right)."""
    plt = pyplot()
    fig, (ax, ax_cov) = plt.subplots(1, 2, figsize=(10, 5), width_ratios=(3, 2))
    pts = scan.points()
    ax.plot(pts[:, 0], pts[:, 1], ".", ms=2, color="0.55")
    ax.plot([0], [0], "k^", ms=6)
    extent = float(np.ptp(pts, axis=0).max()) if len(pts) > 1 else 1.0
    gain = 1.0
    if len(lines):
        typical = float(np.median([np.ptp(_band(lines, k, 1.0, 3)[[1, 4], :], axis=0).max()
                                   for k in range(len(lines))]))  # 2σ width at the midpoint
        gain = 10.0 ** max(0, math.ceil(math.log10(0.01 * max(extent, 1e-3) / max(typical, 1e-9))))
    for k in range(len(lines)):
        color = f"C{(0, 1, 2, 3, 4, 5, 6, 8, 9)[k % 9]}"  # not C7: the points' grey
        ax.plot(*np.stack([lines.start[k], lines.end[k]], 1), "-", lw=1.5, color=color)
        ax.fill(*_band(lines, k, gain).T, color=color, alpha=0.3, lw=0)
        ellipse = _ellipse(lines.covariance[k]) * [1e3, 1e3]
        ax_cov.plot(ellipse[:, 0], ellipse[:, 1], color=color, lw=1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (sensor frame)")
    ax.set_ylabel("y [m]")
    ax.set_title(f"scan {index}, t = {t:.3f} s: {len(lines)} lines (2σ bands ×{gain:g})",
                 fontsize=9)
    ax_cov.set_xlabel("ρ error [mm]")
    ax_cov.set_ylabel("α error [mrad]")
    ax_cov.set_title("2σ ellipses of (ρ, α)", fontsize=9)
    ax_cov.axhline(0, color="0.8", lw=0.5)
    ax_cov.axvline(0, color="0.8", lw=0.5)
    fig.tight_layout()
    return png_bytes(fig, dpi=100)


def write_unevenness_png(png: Path, records) -> None:
    """U of each input's scans against time since its first scan, to PNG (atomically)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 4))
    for r in records:
        t = np.array([s["t"] for s in r["scans"]])
        u = np.array([np.nan if s["U"] is None else s["U"] for s in r["scans"]])
        label = r["height"] if r["height"] is not None else Path(r["path"]).name
        s = r["summary"]["U"]
        ax.plot(t - t[0], u, lw=0.8, label=f"{label}: mean {s['mean']:.3g}, var {s['variance']:.3g}"
                if s["mean"] is not None and s["variance"] is not None else str(label))
    ax.set_xlabel("time since first scan [s]")
    ax.set_ylabel("unevenness U = P/C")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, png, dpi=110)
