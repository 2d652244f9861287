"""Compiled joint compatibility branch and bound (the kernel of :mod:`lfcs.localization.matching.jcbb`).

:func:`jcbb_kernel` searches the pairings of one scan (Neira & Tardos 2001):
each observed line takes one of its individually compatible map lines or
none, a partial hypothesis is extended only while it stays **jointly**
compatible, and the hypothesis with the most pairings wins.  The observed
lines are searched fewest candidates first, and an observed line is left
unpaired only when that can *add* pairings: among hypotheses with as many
pairings, the one that pairs the least ambiguous lines is kept, and for the
lines it pairs, the map lines with the smallest joint NIS.  (Taking the
smallest NIS over every hypothesis with as many pairings instead was tried:
it matches the wrong map lines when the prediction is wrong -- the smallest
NIS agrees best with the wrong prior -- and the intel log did not recover
from a missed turn; ``tests/test_recovery.py``.)  A branch is cut when it
cannot reach more pairings than the best so far, or only as many with a NIS
already no smaller (the NIS of a hypothesis only grows as pairs are added).  The joint test uses the linear ``(rho, alpha)`` model of
:mod:`lfcs.localization.ekf` at the predicted pose: the joint NIS of a set of pairs equals
the sum of the sequential NIS of linear Kalman updates of a pose correction
``delta`` (prior ``0``, covariance ``P``) by those pairs, so adding one pair
costs one 2x2 update, whatever the depth.  ``tests/test_jcbb.py`` checks it
against the stacked ``nu^T S^-1 nu`` and an exhaustive search.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["jcbb_kernel"]


@njit(cache=True)
def _extend(dx, P, q, data, out_dx, out_P):
    """Condition ``(dx, P)`` on pair ``q``; returns the pair's NIS (``inf`` if singular)."""
    c, s = data[q, 6], data[q, 7]
    # nu' = nu - H dx with H = [[-c, -s, 0], [0, 0, -1]]
    n0 = data[q, 1] + c * dx[0] + s * dx[1]
    n1 = data[q, 2] + dx[2]
    # PH^T columns: PH0 = -(c P[:, 0] + s P[:, 1]), PH1 = -P[:, 2]
    a0 = -(c * P[0, 0] + s * P[0, 1])
    a1 = -(c * P[1, 0] + s * P[1, 1])
    a2 = -(c * P[2, 0] + s * P[2, 1])
    b0, b1, b2 = -P[0, 2], -P[1, 2], -P[2, 2]
    s00 = -(c * a0 + s * a1) + data[q, 3]
    s01 = -(c * b0 + s * b1) + data[q, 4]
    s11 = -b2 + data[q, 5]
    det = s00 * s11 - s01 * s01
    if not det > 0.0:
        return np.inf
    i00, i01, i11 = s11 / det, -s01 / det, s00 / det
    nis = n0 * (i00 * n0 + i01 * n1) + n1 * (i01 * n0 + i11 * n1)
    # K = PH^T S^-1 (3 x 2)
    ph = ((a0, b0), (a1, b1), (a2, b2))
    for r in range(3):
        k0 = ph[r][0] * i00 + ph[r][1] * i01
        k1 = ph[r][0] * i01 + ph[r][1] * i11
        out_dx[r] = dx[r] + k0 * n0 + k1 * n1
        for col in range(3):
            # P' = P - K (PH^T)^T
            out_P[r, col] = P[r, col] - (k0 * ph[col][0] + k1 * ph[col][1])
    return nis


@njit(cache=True)
def _candidate_lists(p_obs, data, k_n):
    """Per observed line its pairs sorted by ``d^2`` (CSR ``start``/``sorted_q``);
    the observed lines with candidates, fewest candidates first."""
    counts = np.zeros(k_n, np.intp)
    for q in range(p_obs.shape[0]):
        counts[p_obs[q]] += 1
    order_obs = np.argsort(counts, kind="mergesort")
    levels = 0
    for k in range(k_n):
        levels += counts[k] > 0
    start = np.zeros(k_n + 1, np.intp)
    for k in range(k_n):
        start[k + 1] = start[k] + counts[k]
    sorted_q = np.argsort(p_obs * 1e9 + data[:, 0], kind="mergesort")
    return counts, start, sorted_q, order_obs[k_n - levels:]


@njit(cache=True)
def jcbb_kernel(p_obs, p_map, data, k_n, m_n, P, thresholds, max_nodes, shared):
    """The jointly compatible hypothesis with the most pairings.

    Parameters
    ----------
    p_obs, p_map : ndarray of int, shape (n,)
        Individually compatible pairs (observed line, map line).
    data : ndarray, shape (n, 8)
        Per pair as returned by :func:`lfcs.kernels.matching.gated_pairs`.
    k_n, m_n : int
        Observed lines and map lines.
    P : ndarray, shape (3, 3)
        Predicted sensor pose covariance.
    thresholds : ndarray, shape (>= k_n + 1,)
        ``thresholds[m]``: joint gate of ``m`` pairs (chi-square, ``2 m`` dof).
    max_nodes : int
        Budget of joint tests; past it the best hypothesis found so far is returned.
    shared : bool
        Whether several observed lines may pair with the same map line.

    Returns
    -------
    pairs : ndarray of int, shape (m,)
        Indices into ``p_obs``/``p_map`` of the chosen pairs, by observed line.
    nis : float
        Their joint NIS.
    nodes : int
        Joint tests spent.
    """
    counts, start, sorted_q, ord_lv = _candidate_lists(p_obs, data, k_n)
    levels = ord_lv.shape[0]
    dx = np.zeros((levels + 1, 3))
    Ps = np.zeros((levels + 1, 3, 3))
    Ps[0] = P
    nis = np.zeros(levels + 1)
    cnt = np.zeros(levels + 1, np.intp)
    pos = np.zeros(levels + 1, np.intp)
    assign = np.full(levels + 1, -1, np.intp)
    best = np.full(levels, -1, np.intp)
    used = np.zeros(m_n, np.intp)
    best_n, best_nis, nodes = 0, np.inf, 0
    lv = 0
    while lv >= 0:
        if lv == levels:
            if cnt[lv] > best_n or (cnt[lv] == best_n and nis[lv] < best_nis):
                best_n, best_nis = cnt[lv], nis[lv]
                best[:] = assign[:levels]
            lv -= 1
            continue
        if assign[lv] >= 0:                        # back from the branch taken here
            used[p_map[assign[lv]]] -= 1
            assign[lv] = -1
        reach = cnt[lv] + levels - lv                 # most pairs this branch can reach
        if reach < best_n or (reach == best_n and nis[lv] >= best_nis):
            lv -= 1                                    # NIS only grows: nothing better here
            continue
        k = ord_lv[lv]
        opt = pos[lv]
        pos[lv] += 1
        if opt < counts[k] and nodes < max_nodes:
            q = sorted_q[start[k] + opt]
            if not shared and used[p_map[q]] > 0:
                continue
            nodes += 1
            step = _extend(dx[lv], Ps[lv], q, data, dx[lv + 1], Ps[lv + 1])
            if nis[lv] + step <= thresholds[cnt[lv] + 1] and (
                    reach > best_n or nis[lv] + step < best_nis):
                nis[lv + 1] = nis[lv] + step
                cnt[lv + 1] = cnt[lv] + 1
                assign[lv] = q
                used[p_map[q]] += 1
                pos[lv + 1] = 0
                lv += 1
            continue
        if opt <= counts[k] and cnt[lv] + (levels - lv - 1) > best_n:
            pos[lv] = counts[k] + 1                # the null branch, once
            dx[lv + 1] = dx[lv]
            Ps[lv + 1] = Ps[lv]
            nis[lv + 1] = nis[lv]
            cnt[lv + 1] = cnt[lv]
            pos[lv + 1] = 0
            lv += 1
            continue
        lv -= 1
    return best[best >= 0], best_nis if best_n > 0 else 0.0, nodes
