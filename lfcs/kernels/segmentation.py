"""Compiled split-and-merge kernel (numba): the inner loops of :mod:`lfcs.scans.extract`.

One call per scan does, without leaving compiled code:

1. **range gating** -- beams outside ``[lo, hi]`` (NaN, inf, 0, too near or
   too far) are dropped;
2. **continuity** -- consecutive points are in one run when their distance is
   at most ``gap + slope * k * min(r0, r1)`` (``k`` beams apart; the adaptive
   break-point rule of Borges & Aldon with ``slope = |dphi| / sin(lambda)``);
3. **isolated-outlier removal** -- a point cut from both neighbours is
   dropped and the continuity of its neighbours re-tested;
4. **seam** -- on a 360 deg scan the runs are rotated to start at a break,
   so a wall crossing the start/end bearing is one run; a scan without any
   break is a closed loop whose last and first lines are adjacent;
5. **split** -- iterative end-point fit: a run is split at the point farthest
   from the chord of its end points while that distance exceeds both the
   threshold and ``split_sigmas`` deviations of that point's own noise (an
   explicit stack, not recursion); the split point joins neither part, and
   up to two end points per side farther than ``split_sigmas`` deviations
   from the part's fitted line are trimmed (corner points of the
   neighbouring wall that a chord split left behind);
6. **fit** -- weighted ML fit of each line, the same estimator as
   :func:`lfcs.scans.linefit.fit_lines` (TLS start, Fisher-scoring steps on the
   concentrated likelihood) and the covariance of
   :func:`lfcs.noise.line_covariances` (Eqs. 12-18); ``tests/test_extract.py``
   checks both against those reference implementations;
7. **merge** -- the adjacent pair (same run, or across the seam of a loop)
   with the smallest ``chi^2 = e^T (R_i + R_j)^-1 e`` below the gate,
   ``e = (rho_i - rho_j, wrap(alpha_i - alpha_j))``, is merged and refitted,
   until no pair passes;
8. **length filter** on the extreme points projected on the line; lines that
   only short (dropped) pieces kept apart are then offered to the merge again
   (the points of the dropped piece join the merged line).

The numeric duplication of steps 6-7 with the numpy references is the price
of speed (a pure numpy pipeline costs ~1 ms per 180-beam scan).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lfcs.kernels.angles import wrap_angle
from lfcs.kernels.beams import beam_points, continuity, drop_isolated, gate, seam

__all__ = ["extract_kernel", "PARAM_FIELDS"]

#: Order of the float64 parameter vector of :func:`extract_kernel`.
PARAM_FIELDS = ("lo", "hi", "gap", "gap_slope", "remove_isolated", "full_circle", "split",
                "min_points", "min_length", "merge_gate", "sigma_range", "sigma_bearing",
                "iterations", "split_sigmas")

@njit(cache=True)
def _farthest(px, py, a, b, from_point):
    """Interior point of ``[a, b)`` farthest from the chord (from point ``a`` if asked
    or if the chord is degenerate)."""
    dx, dy = px[b - 1] - px[a], py[b - 1] - py[a]
    norm = 0.0 if from_point else math.sqrt(dx * dx + dy * dy)
    best, k = -1.0, -1
    for j in range(a + 1, b - 1):
        ex, ey = px[j] - px[a], py[j] - py[a]
        d = abs(ex * dy - ey * dx) / norm if norm > 1e-9 else math.sqrt(ex * ex + ey * ey)
        if d > best:
            best, k = d, j
    return k, best


@njit(cache=True)
def _split_floor(px, py, q11, q12, q22, a, b, k, n_sigma):
    """``n_sigma`` standard deviations of point ``k`` across the chord of ``[a, b)``."""
    dx, dy = px[b - 1] - px[a], py[b - 1] - py[a]
    norm2 = dx * dx + dy * dy
    if not norm2 > 0:
        return 0.0
    var = (q11[k] * dy * dy - 2.0 * q12[k] * dx * dy + q22[k] * dx * dx) / norm2
    return n_sigma * math.sqrt(max(var, 0.0))


@njit(cache=True)
def _split(px, py, q11, q12, q22, cont, circular, thr, n_sigma, min_points):
    """Lines ``(a, b, run)`` of the iterative end-point fit, in scan order.

    A run splits at its farthest point ``k`` when the distance exceeds both
    ``thr`` and ``n_sigma`` standard deviations of ``k`` across the chord.
    """
    m = px.shape[0]
    la, lb, ls = np.empty(m, np.int64), np.empty(m, np.int64), np.empty(m, np.int64)
    if m == 0:  # no point: no run (run_start below has room for m + 1 boundaries only)
        return la, lb, ls
    sa, sb, ss = np.empty(m + 1, np.int64), np.empty(m + 1, np.int64), np.empty(m + 1, np.int64)
    run_start = np.empty(m + 1, np.int64)
    nrun = 0
    run_start[0] = 0
    for j in range(m):  # run boundaries
        if not cont[j] and j + 1 < m:
            nrun += 1
            run_start[nrun] = j + 1
    nrun += 1
    run_start[nrun] = m
    top = 0
    for r in range(nrun - 1, -1, -1):
        sa[top], sb[top], ss[top] = run_start[r], run_start[r + 1], r
        top += 1
    k_out, loop = 0, circular
    while top > 0:
        top -= 1
        a, b, run = sa[top], sb[top], ss[top]
        if b - a < min_points and not loop:
            continue
        k, dist = _farthest(px, py, a, b, loop)
        if k >= 0 and (loop or (dist > thr and dist > _split_floor(px, py, q11, q12, q22,
                                                                     a, b, k, n_sigma))):
            # the farthest point (a corner) joins neither part; a merge restores it
            sa[top], sb[top], ss[top] = k + 1, b, run
            sa[top + 1], sb[top + 1], ss[top + 1] = a, k, run
            top += 2
        elif b - a >= min_points:
            la[k_out], lb[k_out], ls[k_out] = a, b, run
            k_out += 1
        loop = False
    return la[:k_out], lb[:k_out], ls[:k_out]


@njit(cache=True)
def _fit(px, py, q11, q12, q22, a, b, iterations):
    """ML line of points ``[a, b)`` (indices modulo m): ``(rho, alpha, Rrr, Rra, Raa)``."""
    m = px.shape[0]
    x0, y0 = px[a % m], py[a % m]
    sw = sx = sy = sxx = syy = sxy = 0.0
    for j in range(a, b):
        i = j % m
        x, y = px[i] - x0, py[i] - y0
        sw += 1.0
        sx += x
        sy += y
        sxx += x * x
        syy += y * y
        sxy += x * y
    mx, my = sx / sw, sy / sw
    alpha = 0.5 * math.atan2(-2.0 * (sxy / sw - mx * my), (syy / sw - my * my) - (sxx / sw - mx * mx))
    rho_rel = 0.0
    for _ in range(max(iterations, 1)):
        c, s = math.cos(alpha), math.sin(alpha)
        sw = swu = swv = swuv = swvv = sg = sgu = sguu = 0.0
        for j in range(a, b):
            i = j % m
            x, y = px[i] - x0, py[i] - y0
            q = q11[i] * c * c + 2.0 * q12[i] * c * s + q22[i] * s * s
            dq = 2.0 * ((q22[i] - q11[i]) * c * s + q12[i] * (c * c - s * s))
            pu, pv = x * c + y * s, y * c - x * s
            w = 1.0 / q
            g = w * w * dq
            sw += w
            swu += w * pu
            swv += w * pv
            swuv += w * pu * pv
            swvv += w * pv * pv
            sg += g
            sgu += g * pu
            sguu += g * pu * pu
        rho = swu / sw
        grad = 2.0 * (swuv - rho * swv) - (sguu - 2.0 * rho * sgu + rho * rho * sg)
        info = 2.0 * (swvv - swv * swv / sw)
        step = -grad / info if info > 0 else 0.0
        step = min(max(step, -0.5), 0.5)
        alpha += step
        rho_rel = math.cos(step) * rho + math.sin(step) * swv / sw
    rho = rho_rel + x0 * math.cos(alpha) + y0 * math.sin(alpha)
    if rho < 0:
        rho, alpha = -rho, alpha + math.pi
    alpha = wrap_angle(alpha)
    c, s = math.cos(alpha), math.sin(alpha)
    A = B = C = 0.0
    for j in range(a, b):  # Eqs. 14-18 at the sensor origin (= noise.line_covariances)
        i = j % m
        w = 1.0 / (q11[i] * c * c + 2.0 * q12[i] * c * s + q22[i] * s * s)
        sc = -px[i] * s + py[i] * c
        A += w
        B += w * sc
        C += w * sc * sc
    det = A * C - B * B
    if det > 1e-12 * max(A * C, 1e-300):
        return rho, alpha, C / det, B / det, A / det
    return rho, alpha, math.inf, 0.0, math.inf


@njit(cache=True)
def _off_line(px, py, q11, q12, q22, i, rho, alpha, thr, n_sigma):
    """Whether point ``i`` lies beyond ``n_sigma`` deviations of its noise from a line
    (beyond ``thr`` when ``n_sigma`` is 0)."""
    c, s = math.cos(alpha), math.sin(alpha)
    dist = abs(px[i] * c + py[i] * s - rho)
    if n_sigma <= 0:
        return dist > thr
    q = q11[i] * c * c + 2.0 * q12[i] * c * s + q22[i] * s * s
    return dist > n_sigma * math.sqrt(max(q, 0.0))


@njit(cache=True)
def _trim(px, py, q11, q12, q22, a, b, rho, alpha, thr, n_sigma, min_points):
    """Drop up to 2 end points per side that are off the fitted line (the points of the
    neighbouring wall that a chord split leaves at a corner)."""
    m = px.shape[0]
    for _ in range(2):
        if b - a > min_points and _off_line(px, py, q11, q12, q22, a % m, rho, alpha, thr,
                                            n_sigma):
            a += 1
        if b - a > min_points and _off_line(px, py, q11, q12, q22, (b - 1) % m, rho, alpha,
                                            thr, n_sigma):
            b -= 1
    return a, b


@njit(cache=True)
def _chi2(rho, alpha, cov, i, j):
    e0, e1 = rho[i] - rho[j], wrap_angle(alpha[i] - alpha[j])
    s00, s01, s11 = cov[i, 0] + cov[j, 0], cov[i, 1] + cov[j, 1], cov[i, 2] + cov[j, 2]
    det = s00 * s11 - s01 * s01
    if not det > 0:
        return math.inf
    return (s11 * e0 * e0 - 2.0 * s01 * e0 * e1 + s00 * e1 * e1) / det


@njit(cache=True)
def _merge(px, py, q11, q12, q22, la, lb, ls, rho, alpha, cov, K, circular, gate, iterations):
    """Merge adjacent pairs (in place) by the chi-square test; returns the new count."""
    m = px.shape[0]
    while K >= 2:
        best, best_chi = -1, gate
        for i in range(K - 1):
            if ls[i] == ls[i + 1]:
                chi = _chi2(rho, alpha, cov, i, i + 1)
                if chi <= best_chi:
                    best, best_chi = i, chi
        if circular and _chi2(rho, alpha, cov, K - 1, 0) <= best_chi:
            best = K - 1
        if best < 0:
            break
        if best == K - 1:  # across the seam of a loop: the merged line ends past m
            a, b, drop, keep = la[K - 1], lb[0] + m, 0, K - 1
        else:
            a, b, drop, keep = la[best], lb[best + 1], best + 1, best
        la[keep], lb[keep] = a, b
        rho[keep], alpha[keep], cov[keep, 0], cov[keep, 1], cov[keep, 2] = _fit(
            px, py, q11, q12, q22, a, b, iterations)
        for k in range(drop, K - 1):
            _move(la, lb, ls, rho, alpha, cov, k + 1, k)
        K -= 1
    return K


@njit(cache=True)
def _move(la, lb, ls, rho, alpha, cov, src, dst):
    la[dst], lb[dst], ls[dst], rho[dst], alpha[dst] = la[src], lb[src], ls[src], rho[src], alpha[src]
    cov[dst, 0], cov[dst, 1], cov[dst, 2] = cov[src, 0], cov[src, 1], cov[src, 2]


@njit(cache=True)
def _ends(px, py, la, lb, rho, alpha, k):
    """First and last supporting points of line ``k`` projected on it."""
    m = px.shape[0]
    c, s = math.cos(alpha[k]), math.sin(alpha[k])
    i, j = la[k] % m, (lb[k] - 1) % m
    off_i, off_j = px[i] * c + py[i] * s - rho[k], px[j] * c + py[j] * s - rho[k]
    return px[i] - off_i * c, py[i] - off_i * s, px[j] - off_j * c, py[j] - off_j * s


@njit(cache=True)
def _drop_short(px, py, la, lb, ls, rho, alpha, cov, K, min_length):
    """Remove (in place) lines shorter than ``min_length`` or without a finite covariance."""
    kept = 0
    for k in range(K):
        sx, sy, ex, ey = _ends(px, py, la, lb, rho, alpha, k)
        if (ex - sx) ** 2 + (ey - sy) ** 2 >= min_length * min_length and (
                cov[k, 0] < math.inf and cov[k, 2] < math.inf):
            _move(la, lb, ls, rho, alpha, cov, k, kept)
            kept += 1
    return kept


@njit(cache=True)
def extract_kernel(ranges, cos_t, sin_t, params):
    """Split-and-merge of one scan; see the module docstring.

    Parameters
    ----------
    ranges, cos_t, sin_t : ndarray, shape (n,)
        Ranges (metres) and the cosine/sine of each beam's bearing.
    params : ndarray, shape (14,)
        Values in the order of :data:`PARAM_FIELDS`.

    Returns
    -------
    ndarray, shape (K, 10)
        Per line ``rho, alpha, R_rr, R_ra, R_aa, n_points, start_x, start_y,
        end_x, end_y`` (metres, radians).
    """
    wrap = params[5] > 0
    beams = gate(ranges, params[0], params[1])
    cont = continuity(ranges, cos_t, sin_t, beams, params[2], params[3], wrap)
    if params[4] > 0 and beams.shape[0] > 0:
        beams = drop_isolated(beams, cont, wrap)
        cont = continuity(ranges, cos_t, sin_t, beams, params[2], params[3], wrap)
    circular = False
    if beams.shape[0] > 0:
        beams, cont, circular = seam(beams, cont) if wrap else (beams, cont, False)
    px, py, q11, q12, q22 = beam_points(ranges, cos_t, sin_t, beams, params[10], params[11])
    min_points, iterations = int(params[7]), int(params[12])
    la, lb, ls = _split(px, py, q11, q12, q22, cont, circular and beams.shape[0] >= 2 * min_points,
                        params[6], params[13], min_points)
    K = la.shape[0]
    rho, alpha, cov = np.empty(K), np.empty(K), np.empty((K, 3))
    for k in range(K):
        rho[k], alpha[k], cov[k, 0], cov[k, 1], cov[k, 2] = _fit(px, py, q11, q12, q22,
                                                                  la[k], lb[k], iterations)
        a, b = _trim(px, py, q11, q12, q22, la[k], lb[k], rho[k], alpha[k], params[6],
                     params[13], min_points)
        if a != la[k] or b != lb[k]:
            la[k], lb[k] = a, b
            rho[k], alpha[k], cov[k, 0], cov[k, 1], cov[k, 2] = _fit(px, py, q11, q12, q22,
                                                                      a, b, iterations)
    args = (px, py, q11, q12, q22, la, lb, ls, rho, alpha, cov)
    K = _merge(*args, K, circular, params[9], iterations)
    short = _drop_short(px, py, la, lb, ls, rho, alpha, cov, K, params[8])
    if short < K:  # lines that only short pieces kept apart may merge now
        K = _merge(*args, short, circular, params[9], iterations)
        K = _drop_short(px, py, la, lb, ls, rho, alpha, cov, K, params[8])
    out = np.empty((K, 10))
    for k in range(K):
        out[k, 0], out[k, 1] = rho[k], alpha[k]
        out[k, 2], out[k, 3], out[k, 4] = cov[k, 0], cov[k, 1], cov[k, 2]
        out[k, 5] = lb[k] - la[k]
        out[k, 6], out[k, 7], out[k, 8], out[k, 9] = _ends(px, py, la, lb, rho, alpha, k)
    return out
