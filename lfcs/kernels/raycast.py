"""Compiled ray casting of the crowd simulator (numba).

``cast_kernel`` is the compiled twin of
:func:`lfcs.simulation.raycast.cast_rays_reference` (``tests/test_simulation_raycast.py``
checks that they agree): the first hit of each ray from one origin against
segments and circles together, so occlusion between walls, clutter and
people is exact.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["cast_kernel"]


@njit(cache=True)
def _segment_hit(ox, oy, dx, dy, sx, sy, ex, ey, best):
    vx, vy = ex - sx, ey - sy
    denom = dx * vy - dy * vx
    if abs(denom) <= 1e-12:
        return best
    px, py = sx - ox, sy - oy
    t = (px * vy - py * vx) / denom
    if t <= 1e-9 or t >= best:
        return best
    u = (px * dy - py * dx) / denom
    if u < 0.0 or u > 1.0:
        return best
    return t


@njit(cache=True)
def _circle_hit(ox, oy, dx, dy, cx, cy, r, best):
    px, py = cx - ox, cy - oy
    b = px * dx + py * dy
    c = px * px + py * py - r * r
    disc = b * b - c
    if disc < 0.0:
        return best
    s = math.sqrt(disc)
    t = b - s
    if t <= 1e-9:
        t = b + s          # origin inside the circle: the exit point
    if t <= 1e-9 or t >= best:
        return best
    return t


@njit(cache=True)
def cast_kernel(ox, oy, angles, starts, ends, centers, radii):
    """Distance (metres) along each ray at ``angles`` (radians) from ``(ox, oy)`` to the
    nearest segment ``starts[k]-ends[k]`` or circle ``(centers[k], radii[k])``; ``inf``
    when nothing is hit.  Shapes: angles (n,), starts/ends (S, 2), centers (C, 2),
    radii (C,); returns (n,)."""
    n = angles.shape[0]
    out = np.empty(n)
    for i in range(n):
        dx, dy = math.cos(angles[i]), math.sin(angles[i])
        best = np.inf
        for k in range(starts.shape[0]):
            best = _segment_hit(ox, oy, dx, dy, starts[k, 0], starts[k, 1],
                                ends[k, 0], ends[k, 1], best)
        for k in range(centers.shape[0]):
            best = _circle_hit(ox, oy, dx, dy, centers[k, 0], centers[k, 1], radii[k], best)
        out[i] = best
    return out
