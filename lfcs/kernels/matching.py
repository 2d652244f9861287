"""Compiled Mahalanobis nearest-neighbour matching (the kernel of :mod:`lfcs.localization.matching.nearest`).

:func:`gated_pairs` places the observed segments with the predicted sensor
pose, collects the candidate map lines from the grid cells around them and
returns every valid pair inside the gate (with what a joint test needs);
:func:`match_kernel` keeps, per observed line, the one at the smallest
squared Mahalanobis distance; ``tests/test_matching.py`` checks it against
:meth:`lfcs.localization.matching.nearest.MahalanobisMatcher.match_numpy`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lfcs.kernels.angles import wrap_angle

__all__ = ["match_kernel", "gated_pairs"]


@njit(cache=True)
def match_kernel(kmap, geometry, offsets, items, o_rho, o_alpha, o_cov, o_start, o_end, state):
    """``(obs_index, map_index)``: best map line per observed line.

    The valid pairs of :func:`gated_pairs`, reduced to the smallest ``d^2``
    per observed line.  Ties go to the lowest map index, as ``argmin`` over
    sorted candidates does.

    Returns
    -------
    obs_index, map_index : ndarray of int, shape (m,)
    """
    p_obs, p_map, data = gated_pairs(kmap, geometry, offsets, items, o_rho, o_alpha, o_cov,
                                     o_start, o_end, state)
    k_n = o_rho.shape[0]
    best = np.full(k_n, -1, np.intp)
    best_d2 = np.full(k_n, np.inf)
    for q in range(p_obs.shape[0]):
        k, i, d2 = p_obs[q], p_map[q], data[q, 0]
        if d2 < best_d2[k] or (d2 == best_d2[k] and i < best[k]):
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


@njit(cache=True)
def _candidates(kmap, geometry, offsets, items, ends):
    """Map lines in the grid cells around the placed segments, each once (all without a grid)."""
    use_grid, gx0, gy0, cell = geometry[0] > 0, geometry[1], geometry[2], geometry[3]
    nx, ny = int(geometry[4]), int(geometry[5])
    if not use_grid:
        return np.arange(kmap.shape[0])
    margin = geometry[6]
    lo_x = min(ends[:, 0].min(), ends[:, 2].min()) - margin
    hi_x = max(ends[:, 0].max(), ends[:, 2].max()) + margin
    lo_y = min(ends[:, 1].min(), ends[:, 3].min()) - margin
    hi_y = max(ends[:, 1].max(), ends[:, 3].max()) + margin
    x0 = max(int(math.floor((lo_x - gx0) / cell)), 0)
    x1 = min(int(math.floor((hi_x - gx0) / cell)), nx - 1)
    y0 = max(int(math.floor((lo_y - gy0) / cell)), 0)
    y1 = min(int(math.floor((hi_y - gy0) / cell)), ny - 1)
    total = 0
    for gy in range(y0, y1 + 1):
        if x1 >= x0:
            total += offsets[gy * nx + x1 + 1] - offsets[gy * nx + x0]
    cand = np.empty(total, np.intp)
    seen = np.zeros(kmap.shape[0], np.bool_)       # a segment spans several cells: once each
    n = 0
    for gy in range(y0, y1 + 1):
        if x1 >= x0:
            for q in range(offsets[gy * nx + x0], offsets[gy * nx + x1 + 1]):
                if not seen[items[q]]:
                    seen[items[q]] = True
                    cand[n] = items[q]
                    n += 1
    return cand[:n]


@njit(cache=True)
def gated_pairs(kmap, geometry, offsets, items, o_rho, o_alpha, o_cov, o_start, o_end, state):
    """Every (observed, map) pair passing the checks and the gate.

    The checks and ``d^2`` of :func:`lfcs.localization.matching.nearest.pair_scores` over the
    candidates of the map grid.  ``kmap, geometry, offsets, items`` are
    :attr:`lfcs.localization.matching.nearest.PreparedMap.columns`; ``state`` is the sensor pose
    (3), its covariance (9, row-major), the overlap tolerance, the maximum
    distance (metres) and the gate threshold.

    Returns
    -------
    obs_index, map_index : ndarray of int, shape (n,)
        The pairs, by map line then observed line.
    data : ndarray, shape (n, 8)
        Per pair ``d^2``, the innovation ``(nu_rho, nu_alpha)``, the line noise
        ``R + J Sigma J^T`` (``r_rr, r_ra, r_aa``) and ``cos, sin`` of the
        map line's angle (the measurement Jacobian is
        ``[[-cos, -sin, 0], [0, 0, -1]]``).
    """
    rho, a_lo, a_hi, alpha = kmap[:, 0], kmap[:, 1], kmap[:, 2], kmap[:, 3]
    c_rr, c_ra, c_aa, cos_a, sin_a = kmap[:, 4], kmap[:, 5], kmap[:, 6], kmap[:, 7], kmap[:, 8]
    x, y, th = state[0], state[1], state[2]
    P = state[3:12].reshape(3, 3)
    tol, max_d, thr = state[12], state[13], state[14]
    k_n = o_rho.shape[0]
    c, s = math.cos(th), math.sin(th)
    ends = np.empty((k_n, 4))
    for k in range(k_n):
        for e, pt in ((0, o_start[k]), (2, o_end[k])):
            ends[k, e] = x + c * pt[0] - s * pt[1]
            ends[k, e + 1] = y + s * pt[0] + c * pt[1]
    if k_n == 0:
        return np.zeros(0, np.intp), np.zeros(0, np.intp), np.zeros((0, 8))
    grid = np.append(geometry, max_d + tol)
    cand = _candidates(kmap, grid, offsets, items, ends)
    cap = 16 * k_n + 16
    p_obs = np.empty(cap, np.intp)
    p_map = np.empty(cap, np.intp)
    data = np.empty((cap, 8))
    n = 0
    p00, p01, p02, p11, p12, p22 = P[0, 0], P[0, 1], P[0, 2], P[1, 1], P[1, 2], P[2, 2]
    for q in range(cand.shape[0]):
        i = cand[q]
        ci, si = cos_a[i], sin_a[i]
        rho_f = rho[i] - x * ci - y * si
        if not rho_f > 0.0:                 # facing side: seen from behind never matches
            continue
        j = x * si - y * ci
        r00 = c_rr[i] + 2 * j * c_ra[i] + j * j * c_aa[i]      # J Sigma J^T
        r01 = c_ra[i] + j * c_aa[i]
        m00 = ci * ci * p00 + 2 * ci * si * p01 + si * si * p11 + r00
        m01 = ci * p02 + si * p12 + r01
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
            if not d2 <= thr:
                continue
            if n == cap:
                cap *= 2
                p_obs, p_map, data = _grow(p_obs, cap), _grow(p_map, cap), _grow(data, cap)
            p_obs[n], p_map[n] = k, i
            data[n, 0], data[n, 1], data[n, 2] = d2, nu0, nu1
            data[n, 3] = r00 + o_cov[k, 0, 0]
            data[n, 4] = r01 + o_cov[k, 0, 1]
            data[n, 5] = c_aa[i] + o_cov[k, 1, 1]
            data[n, 6], data[n, 7] = ci, si
            n += 1
    return p_obs[:n].copy(), p_map[:n].copy(), data[:n].copy()


@njit(cache=True)
def _grow(arr, cap):
    """``arr`` copied into a larger array of ``cap`` rows."""
    out = np.empty((cap,) + arr.shape[1:], arr.dtype)
    out[:arr.shape[0]] = arr
    return out
