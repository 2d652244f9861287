"""Compiled ray casting of the crowd simulator (numba).

``cast_kernel`` is the brute-force twin of
:func:`lfcs.simulation.raycast.cast_rays_reference`: every ray against every
segment and circle.  ``cast_culled`` gives the same first hits faster: it
bins the rays by a *pseudo-angle* (a monotonic, trigonometry-free function
of the direction; a counting sort into ``4 n`` bins) and tests each segment
or circle only against the rays of the bins its angular interval from the
origin (widened by ``_EPS``) overlaps, so a ray meets few shapes; the hit
tests are the same arithmetic as the brute force, so the distances are
identical.  Occlusion between
walls, clutter and people stays exact (``tests/test_simulation_raycast.py``
checks both against the numpy reference, hypothesis).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["cast_kernel", "cast_culled", "pseudo_angle"]

#: Widening of every angular interval, pseudo-angle units (about radians).
_EPS = 1e-9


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
    radii (C,); returns (n,).  Brute force: every ray against every shape."""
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


@njit(cache=True)
def pseudo_angle(dx, dy):
    """Monotonic stand-in for ``atan2(dy, dx)`` in ``[0, 4)`` (the "diamond angle"):
    0 along +x, 1 along +y, 2 along -x, 3 along -y; ``(0, 0)`` gives 0."""
    if dx == 0.0 and dy == 0.0:
        return 0.0
    if dy >= 0.0:
        if dx >= 0.0:
            return dy / (dx + dy)
        return 1.0 - dx / (dy - dx)
    if dx < 0.0:
        return 2.0 - dy / (-dx - dy)
    return 3.0 + dx / (dx - dy)


@njit(cache=True)
def _windows(start, lo, hi):
    """Up to two ranges ``(a0, a1, b0, b1)`` of the binned ray order covering every ray
    whose pseudo-angle is in ``[lo, hi]`` taken modulo 4 (``-4 < lo <= hi < 8``); a
    superset (whole bins), which is all exactness needs."""
    nb = start.shape[0] - 1
    bl, bh = int(math.floor(lo * (nb / 4.0))), int(math.floor(hi * (nb / 4.0)))
    if bh - bl >= nb - 1:
        return 0, start[nb], 0, 0
    if bl < 0:
        return start[bl + nb], start[nb], 0, start[bh + 1]
    if bh >= nb:
        return start[bl], start[nb], 0, start[bh - nb + 1]
    return start[bl], start[bh + 1], 0, 0


@njit(cache=True)
def _arc(ax, ay, bx, by):
    """Pseudo-angle interval ``(lo, hi)`` (``hi >= lo``, may pass 4) of the short
    arc between directions ``a`` and ``b``, widened by ``_EPS``."""
    if ax * by - ay * bx < 0.0:
        ax, ay, bx, by = bx, by, ax, ay
    lo, hi = pseudo_angle(ax, ay), pseudo_angle(bx, by)
    if hi < lo:
        hi += 4.0
    return lo - _EPS, hi + _EPS


@njit(cache=True)
def _binned_rays(angles, dx, dy, nbins):
    """Directions of the rays into ``dx, dy`` and the rays grouped by pseudo-angle bin
    (``nbins`` bins over ``[0, 4)``, a counting sort): ``start`` (nbins + 1,) offsets
    into ``order`` (n,)."""
    n = angles.shape[0]
    bins = np.empty(n, np.int64)
    start = np.zeros(nbins + 1, np.int64)
    for i in range(n):
        dx[i], dy[i] = math.cos(angles[i]), math.sin(angles[i])
        b = min(int(pseudo_angle(dx[i], dy[i]) * (nbins / 4.0)), nbins - 1)
        bins[i] = b
        start[b + 1] += 1
    for b in range(nbins):
        start[b + 1] += start[b]
    fill = start.copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        order[fill[bins[i]]] = i
        fill[bins[i]] += 1
    return start, order


@njit(cache=True)
def _cast_segments(ox, oy, dx, dy, start, order, starts, ends, out):
    n = dx.shape[0]
    for k in range(starts.shape[0]):
        sx, sy, ex, ey = starts[k, 0], starts[k, 1], ends[k, 0], ends[k, 1]
        ax, ay, bx, by = sx - ox, sy - oy, ex - ox, ey - oy
        cross = ax * by - ay * bx
        if abs(cross) <= 1e-12 * (abs(ax) + abs(ay)) * (abs(bx) + abs(by)):
            a0, a1, b0, b1 = 0, n, 0, 0          # origin on the segment's line: every ray
        else:
            lo, hi = _arc(ax, ay, bx, by)
            a0, a1, b0, b1 = _windows(start, lo, hi)
        for j in range(a0, a1):
            i = order[j]
            out[i] = _segment_hit(ox, oy, dx[i], dy[i], sx, sy, ex, ey, out[i])
        for j in range(b0, b1):
            i = order[j]
            out[i] = _segment_hit(ox, oy, dx[i], dy[i], sx, sy, ex, ey, out[i])


@njit(cache=True)
def _cast_circles(ox, oy, dx, dy, start, order, centers, radii, out):
    n = dx.shape[0]
    for k in range(centers.shape[0]):
        cx, cy, r = centers[k, 0], centers[k, 1], radii[k]
        px, py = cx - ox, cy - oy
        d2 = px * px + py * py
        if d2 <= r * r * (1.0 + 1e-9) + 1e-18:
            a0, a1, b0, b1 = 0, n, 0, 0          # origin inside: every ray
        else:
            d = math.sqrt(d2)
            ux, uy, sb = px / d, py / d, r / d
            cb = math.sqrt(max(1.0 - sb * sb, 0.0))
            lo, hi = _arc(ux * cb + uy * sb, uy * cb - ux * sb,      # the two tangents
                          ux * cb - uy * sb, uy * cb + ux * sb)
            a0, a1, b0, b1 = _windows(start, lo, hi)
        for j in range(a0, a1):
            i = order[j]
            out[i] = _circle_hit(ox, oy, dx[i], dy[i], cx, cy, r, out[i])
        for j in range(b0, b1):
            i = order[j]
            out[i] = _circle_hit(ox, oy, dx[i], dy[i], cx, cy, r, out[i])


@njit(cache=True)
def cast_culled(ox, oy, angles, starts, ends, centers, radii):
    """Same result as :func:`cast_kernel` (identical distances), testing each shape only
    against the rays of its angular interval (see the module docstring)."""
    n = angles.shape[0]
    dx, dy = np.empty(n), np.empty(n)
    start, order = _binned_rays(angles, dx, dy, max(4 * n, 64))
    out = np.full(n, np.inf)
    _cast_segments(ox, oy, dx, dy, start, order, starts, ends, out)
    _cast_circles(ox, oy, dx, dy, start, order, centers, radii, out)
    return out
