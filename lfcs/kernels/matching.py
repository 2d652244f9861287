"""Compiled Mahalanobis nearest-neighbour matching (the kernel of :mod:`lfcs.localization.matching`).

:func:`match_kernel` places the observed segments with the predicted sensor
pose, collects the candidate map lines from the grid cells around them and
keeps, per observed line, the valid candidate at the smallest squared
Mahalanobis distance; ``tests/test_matching.py`` checks it against
:meth:`lfcs.localization.matching.MahalanobisMatcher.match_numpy`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lfcs.kernels.angles import wrap_angle

__all__ = ["match_kernel"]


@njit(cache=True)
def match_kernel(kmap, geometry, offsets, items, o_rho, o_alpha, o_cov, o_start, o_end, state):
    """``(obs_index, map_index)``: best map line per observed line.

    The checks and ``d^2`` of :func:`lfcs.localization.matching.pair_scores` over the
    candidates of the map grid.  ``kmap, geometry, offsets, items`` are
    :attr:`lfcs.localization.matching.PreparedMap.columns`; ``state`` is the sensor pose
    (3), its covariance (9, row-major), the overlap tolerance, the maximum
    distance (metres) and the gate threshold.  Ties go to the lowest map
    index, as ``argmin`` over sorted candidates does.

    Returns
    -------
    obs_index, map_index : ndarray of int, shape (m,)
    """
    rho, a_lo, a_hi, alpha = kmap[:, 0], kmap[:, 1], kmap[:, 2], kmap[:, 3]
    c_rr, c_ra, c_aa, cos_a, sin_a = kmap[:, 4], kmap[:, 5], kmap[:, 6], kmap[:, 7], kmap[:, 8]
    use_grid, gx0, gy0, cell = geometry[0] > 0, geometry[1], geometry[2], geometry[3]
    nx, ny = int(geometry[4]), int(geometry[5])
    x, y, th = state[0], state[1], state[2]
    P = state[3:12].reshape(3, 3)
    tol, max_d, thr = state[12], state[13], state[14]
    k_n = o_rho.shape[0]
    m_n = rho.shape[0]
    c, s = math.cos(th), math.sin(th)
    ends = np.empty((k_n, 4))
    lo_x = lo_y = np.inf
    hi_x = hi_y = -np.inf
    for k in range(k_n):
        for e, pt in ((0, o_start[k]), (2, o_end[k])):
            ex = x + c * pt[0] - s * pt[1]
            ey = y + s * pt[0] + c * pt[1]
            ends[k, e], ends[k, e + 1] = ex, ey
            lo_x, hi_x = min(lo_x, ex), max(hi_x, ex)
            lo_y, hi_y = min(lo_y, ey), max(hi_y, ey)
    # candidates: every line (brute) or those in the grid cells around the placed segments
    if use_grid:
        margin = max_d + tol
        x0 = max(int(math.floor((lo_x - margin - gx0) / cell)), 0)
        x1 = min(int(math.floor((hi_x + margin - gx0) / cell)), nx - 1)
        y0 = max(int(math.floor((lo_y - margin - gy0) / cell)), 0)
        y1 = min(int(math.floor((hi_y + margin - gy0) / cell)), ny - 1)
        total = 0
        for gy in range(y0, y1 + 1):
            if x1 >= x0:
                total += offsets[gy * nx + x1 + 1] - offsets[gy * nx + x0]
        cand = np.empty(total, np.intp)
        n = 0
        for gy in range(y0, y1 + 1):
            if x1 >= x0:
                for q in range(offsets[gy * nx + x0], offsets[gy * nx + x1 + 1]):
                    cand[n] = items[q]
                    n += 1
    else:
        cand = np.arange(m_n)
        n = m_n
    best = np.full(k_n, -1, np.intp)
    best_d2 = np.full(k_n, np.inf)
    p00, p01, p02, p11, p12, p22 = P[0, 0], P[0, 1], P[0, 2], P[1, 1], P[1, 2], P[2, 2]
    for q in range(n):
        i = cand[q]
        ci, si = cos_a[i], sin_a[i]
        rho_f = rho[i] - x * ci - y * si
        if not rho_f > 0.0:                 # facing side: seen from behind never matches
            continue
        j = x * si - y * ci
        m00 = (ci * ci * p00 + 2 * ci * si * p01 + si * si * p11 + c_rr[i]
               + 2 * j * c_ra[i] + j * j * c_aa[i])
        m01 = ci * p02 + si * p12 + c_ra[i] + j * c_aa[i]
        m11 = p22 + c_aa[i]
        for k in range(k_n):
            ax, ay, bx, by = ends[k, 0], ends[k, 1], ends[k, 2], ends[k, 3]
            if (abs(rho[i] - ax * ci - ay * si) > max_d
                    or abs(rho[i] - bx * ci - by * si) > max_d):
                continue
            u0, u1 = -ax * si + ay * ci, -bx * si + by * ci
            if max(min(u0, u1), a_lo[i]) - min(max(u0, u1), a_hi[i]) > tol:
                continue
            s00 = m00 + o_cov[k, 0, 0]
            s01 = m01 + o_cov[k, 0, 1]
            s11 = m11 + o_cov[k, 1, 1]
            det = s00 * s11 - s01 * s01
            if not det > 0.0:
                continue
            nu0 = o_rho[k] - rho_f
            nu1 = wrap_angle(o_alpha[k] - alpha[i] + th)
            d2 = (s11 * nu0 * nu0 - 2 * s01 * nu0 * nu1 + s00 * nu1 * nu1) / det
            if d2 <= thr and (d2 < best_d2[k] or (d2 == best_d2[k] and i < best[k])):
                best_d2[k] = d2
                best[k] = i
    m = 0
    for k in range(k_n):
        m += best[k] >= 0
    obs_index = np.empty(m, np.intp)
    map_index = np.empty(m, np.intp)
    m = 0
    for k in range(k_n):
        if best[k] >= 0:
            obs_index[m], map_index[m] = k, best[k]
            m += 1
    return obs_index, map_index
