"""Compiled beam preprocessing of the split-and-merge kernel (numba): steps 1-4 of
:mod:`lfcs.kernels.segmentation` -- range gating, continuity, isolated-outlier
removal, the seam of a 360° scan -- and the points with their Eq. 12 covariances."""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["gate", "continuity", "drop_isolated", "beam_points", "seam"]



@njit(cache=True)
def gate(ranges, lo, hi):
    beams = np.empty(ranges.shape[0], np.int64)
    m = 0
    for i in range(ranges.shape[0]):
        r = ranges[i]
        if r >= lo and r <= hi:  # False for NaN
            beams[m] = i
            m += 1
    return beams[:m]


@njit(cache=True)
def continuity(ranges, cos_t, sin_t, beams, gap, slope, wrap):
    """``cont[j]``: points ``j`` and ``j+1`` (``m-1`` and ``0`` when ``wrap``) in one run."""
    m, n = beams.shape[0], ranges.shape[0]
    cont = np.zeros(m, np.bool_)
    for j in range(m):
        k = j + 1
        if k == m:
            if not wrap or m < 2:
                break
            k = 0
        i0, i1 = beams[j], beams[k]
        steps = i1 - i0 if k > j else i1 + n - i0
        r0, r1 = ranges[i0], ranges[i1]
        dx = r1 * cos_t[i1] - r0 * cos_t[i0]
        dy = r1 * sin_t[i1] - r0 * sin_t[i0]
        thr = gap + slope * steps * min(r0, r1)
        cont[j] = dx * dx + dy * dy <= thr * thr
    return cont


@njit(cache=True)
def drop_isolated(beams, cont, wrap):
    m = beams.shape[0]
    keep = np.ones(m, np.bool_)
    for j in range(m):
        left = cont[j - 1] if (j > 0 or wrap) else False
        keep[j] = left or cont[j]
    return beams[keep]


@njit(cache=True)
def beam_points(ranges, cos_t, sin_t, beams, sigma_range, sigma_bearing):
    m = beams.shape[0]
    px, py = np.empty(m), np.empty(m)
    q11, q12, q22 = np.empty(m), np.empty(m), np.empty(m)
    vd = sigma_range * sigma_range
    for j in range(m):
        i = beams[j]
        r, c, s = ranges[i], cos_t[i], sin_t[i]
        vt = (r * sigma_bearing) ** 2
        px[j], py[j] = r * c, r * s
        q11[j] = vd * c * c + vt * s * s  # Eq. 12
        q22[j] = vd * s * s + vt * c * c
        q12[j] = (vd - vt) * c * s
    return px, py, q11, q12, q22


@njit(cache=True)
def seam(beams, cont):
    """Rotate a 360 deg scan's points to start after a break; ``circular`` if none."""
    m = beams.shape[0]
    if m < 2 or not cont[m - 1]:
        cont[m - 1] = False
        return beams, cont, False
    for j in range(m):
        if not cont[j]:
            order = np.concatenate((np.arange(j + 1, m), np.arange(0, j + 1)))
            return beams[order], cont[order], False
    return beams, cont, True
