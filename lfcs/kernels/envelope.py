"""Compiled bearing coverage of the audit's envelope test (numba).

``covered_fraction`` is the compiled twin of
``lfcs.audit.envelope.bounded_fraction`` for one block of points and its
candidate faces: per point, each face's part within ``reach`` as an interval
of bearings (the arithmetic of :func:`lfcs.audit.visibility.angular_intervals`,
every face counting from both sides), then the measure of their union (the
sweep of ``envelope._union_length``: intervals past ``+pi`` continue from
``-pi``).  ``tests/test_audit_bounded_mask.py`` checks it against the numpy
path.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lfcs.kernels.angles import wrap_angle

__all__ = ["covered_fraction"]

_FACE_EPS = 1e-9    # metres: a point this close to a face's line does not count it
_SPAN_EPS = 1e-12   # radians: narrower intervals are dropped


@njit(cache=True)
def _interval(px, py, sx, sy, ex, ey, ca, sa, reach):
    """``(lo, span)`` of the face's part within ``reach`` of ``(px, py)``; span < 0: none."""
    rx, ry = sx - px, sy - py
    rho_f = rx * ca + ry * sa
    if abs(rho_f) <= _FACE_EPS:
        return 0.0, -1.0
    dx, dy = ex - sx, ey - sy
    a = dx * dx + dy * dy
    b = rx * dx + ry * dy
    disc = b * b - a * (rx * rx + ry * ry - reach * reach)
    if not disc > 0.0:
        return 0.0, -1.0
    sq = math.sqrt(disc)
    t0 = min(max((-b - sq) / a, 0.0), 1.0)
    t1 = min(max((-b + sq) / a, 0.0), 1.0)
    if not t1 > t0:
        return 0.0, -1.0
    th0 = math.atan2(ry + t0 * dy, rx + t0 * dx)
    th1 = math.atan2(ry + t1 * dy, rx + t1 * dx)
    span = wrap_angle(th1 - th0)
    lo = th0 if span >= 0 else th1
    span = abs(span)
    if not span > _SPAN_EPS:
        return 0.0, -1.0
    return lo, span


@njit(cache=True)
def _union(lo, hi, n):
    """Measure of the union of the intervals ``[lo[k], hi[k]]``, ``k < n`` (radians)."""
    order = np.argsort(lo[:n])
    total, reach = 0.0, -np.inf
    for k in order:
        start = max(lo[k], reach)
        if hi[k] > start:
            total += hi[k] - start
        reach = max(reach, hi[k])
    return total


@njit(cache=True)
def covered_fraction(points, starts, ends, cos_alpha, sin_alpha, reach):
    """Fraction of bearings (in ``[0, 1]``) at which a face lies within ``reach`` metres of
    each point.  Shapes: points (C, 2), starts/ends (M, 2) metres, cos_alpha/sin_alpha (M,)
    of the faces' line angles; returns (C,)."""
    n_faces = starts.shape[0]
    ca, sa = cos_alpha, sin_alpha
    lo = np.empty(2 * n_faces)
    hi = np.empty(2 * n_faces)
    out = np.zeros(points.shape[0])
    for i in range(points.shape[0]):
        n = 0
        for k in range(n_faces):
            a, span = _interval(points[i, 0], points[i, 1], starts[k, 0], starts[k, 1],
                                ends[k, 0], ends[k, 1], ca[k], sa[k], reach)
            if span < 0.0:
                continue
            lo[n], hi[n] = a, min(a + span, math.pi)
            n += 1
            if a + span > math.pi:          # the part past +pi, moved to -pi
                lo[n], hi[n] = -math.pi, a + span - 2.0 * math.pi
                n += 1
        out[i] = min(max(_union(lo, hi, n) / (2.0 * math.pi), 0.0), 1.0)
    return out
