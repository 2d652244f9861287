"""Maximum-likelihood odometry noise from a log with known poses (``lfcs fit-motion``).

Between consecutive scans with known poses ``x_i`` and ``x_j`` the
odometry model is chained over every scan interval in between, as the filter
does, from ``x_i`` with zero covariance: the prediction ``x^_j`` and its
covariance ``P_j``.  With the linear noise of
:mod:`lfcs.localization.motion.odometry` ``P_j = sum_p c_p B_jp`` is linear in
the six coefficients ``c`` (the Jacobians depend only on the odometry), so
the negative log-likelihood of the errors ``e_j = x_j - x^_j``::

    L(c) = sum_j log det P_j(c) + e_j^T P_j(c)^-1 e_j

is minimized over ``c`` in ``[1e-10, 1]`` by projected Fisher scoring (the
gradient and the information of a covariance linear in its parameters are
closed forms; numpy only, so no BLAS thread start-up per iteration, which
cost L-BFGS-B 7 ms a call on a loaded two-core machine); the systematic
``scale`` and ``drift`` (optional) by an outer Nelder-Mead search.  At the optimum the mean NEES
``e^T P^-1 e`` is 3 when one overall scale of ``c`` is free (it is), so the
fit is consistent by construction on the log it was fitted on; the NEES of
another model or log (:func:`consecutive_nees`) says how consistent it is.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from lfcs.gating import chi2_quantile
from lfcs.geometry import angle_diff
from lfcs.localization.motion.odometry import (
    NOISE_COEFFICIENTS,
    OdometryParams,
    increments,
    noise_bases,
)

__all__ = ["PosePairs", "pose_pairs", "consecutive_nees", "nees_band", "fit_odometry",
           "MotionFit", "pairing_problem", "MIN_PAIRS", "NOISE_ITERATIONS", "BIAS_EVALUATIONS",
           "NOISE_BOUNDS"]


class PosePairs(NamedTuple):
    """Consecutive known poses: scan indices ``i`` (K,) and ``j`` (K,) of the log."""

    i: np.ndarray
    j: np.ndarray


def pose_pairs(known) -> PosePairs:
    """Pairs of consecutive scans with a known pose (``known`` (N,) bool)."""
    idx = np.flatnonzero(np.asarray(known, bool))
    return PosePairs(idx[:-1], idx[1:])


def _error(truth, pred) -> np.ndarray:
    return np.array([truth[0] - pred[0], truth[1] - pred[1], float(angle_diff(truth[2], pred[2]))])


def consecutive_nees(model, t, odom, truth, pairs: PosePairs) -> np.ndarray:
    """NEES ``e^T P^-1 e`` (K,) of any motion model chained between each pair.

    Parameters
    ----------
    model : lfcs.components.MotionModel
    t : ndarray, shape (N,)
        Scan times, seconds.
    odom : ndarray, shape (N, 3)
        Odometry pose of each scan.
    truth : ndarray, shape (N, 3)
        Known poses (used at the pair indices).
    """
    uses_dt = bool(getattr(model, "uses_dt", False))
    out = np.empty(len(pairs.i))
    for n, (i, j) in enumerate(zip(pairs.i, pairs.j)):
        x, P = np.asarray(truth[i], float), np.zeros((3, 3))
        for k in range(i, j):
            if uses_dt:
                x, P = model.predict(x, P, odom[k], odom[k + 1], dt=t[k + 1] - t[k])
            else:
                x, P = model.predict(x, P, odom[k], odom[k + 1])
        e = _error(truth[j], x)
        out[n] = float(e @ np.linalg.pinv(P, hermitian=True) @ e)  # P may be singular
    return out


def nees_band(count: int, probability: float = 0.95, dof: int = 3) -> tuple[float, float]:
    """Two-sided band of the mean of ``count`` chi-square(``dof``) NEES values."""
    lo = chi2_quantile(0.5 * (1 - probability), dof * count) / count
    hi = chi2_quantile(0.5 * (1 + probability), dof * count) / count
    return lo, hi


def _steps(pairs: PosePairs):
    """The scan intervals of every pair, pair after pair.

    Returns ``k`` (S,) the intervals (scan ``k`` to ``k + 1``), ``owner`` (S,)
    their pair, ``first`` (K,) and ``last`` (K,) the positions in ``k`` of
    each pair's first and last interval.
    """
    i, j = np.asarray(pairs.i, np.int64), np.asarray(pairs.j, np.int64)
    lengths = j - i
    if (lengths <= 0).any():
        raise ValueError("each pair needs j > i")
    last = np.cumsum(lengths) - 1
    first = last + 1 - lengths
    owner = np.repeat(np.arange(len(i)), lengths)
    return i[owner] + np.arange(int(lengths.sum())) - first[owner], owner, first, last


def _bases(t, odom, truth, pairs, scale, drift):
    """Errors (K, 3) and per-coefficient covariances (K, 6, 3, 3) of every pair.

    All pairs at once: the heading before an interval is the pair's first
    known heading plus the turns before it, the positions running sums of
    the increments turned into the map frame.  The Jacobians ``G`` of the
    later steps multiply to ``[[1, 0, -(y_j - y)], [0, 1, x_j - x], [0, 0, 1]]``
    (``(x, y)`` the position after the interval, ``(x_j, y_j)`` the pair's
    end), so ``P_j = sum_k A_k M_k A_k^T`` with ``A_k`` that product times
    ``V_k`` -- the recursion ``P' = G P G^T + V M V^T`` unrolled.
    """
    k, owner, first, last = _steps(pairs)
    truth = np.asarray(truth, float)
    u = increments(np.asarray(odom, float), scale, drift)[k]
    start = truth[np.asarray(pairs.i)]
    turned = np.cumsum(u[:, 2]) - u[:, 2]                 # turns before each interval
    heading = start[owner, 2] + turned - turned[first][owner]
    c, s = np.cos(heading), np.sin(heading)
    step = np.column_stack([c * u[:, 0] - s * u[:, 1], s * u[:, 0] + c * u[:, 1]])
    walked = np.cumsum(step, axis=0)
    after = walked - (walked[first] - step[first])[owner]  # from the pair's first pose
    end = np.column_stack([start[:, :2] + after[last], heading[last] + u[last, 2]])
    known = truth[np.asarray(pairs.j)]
    E = np.column_stack([known[:, :2] - end[:, :2], angle_diff(known[:, 2], end[:, 2])])
    rest = after[last][owner] - after
    A = np.zeros((len(k), 3, 3))
    A[:, 0, 0], A[:, 0, 1], A[:, 1, 0], A[:, 1, 1], A[:, 2, 2] = c, -s, s, c, 1.0
    A[:, 0, 2], A[:, 1, 2] = -rest[:, 1], rest[:, 0]
    basis = noise_bases(u, np.diff(np.asarray(t, float))[k])
    B = np.empty((len(first), 6, 3, 3))
    for p in range(6):  # one coefficient at a time: (S, 3, 3) in memory, not (S, 6, 3, 3)
        B[:, p] = np.add.reduceat(np.einsum("sab,sb,scb->sac", A, basis[:, p], A), first)
    return E, B


def _score_terms(c, E, B):
    """Negative log-likelihood, its gradient (6,) and Fisher information (6, 6) in ``c``.

    ``P_k = sum_p c_p B_kp``, ``a_k = P_k^-1 e_k``: the gradient is
    ``sum_k tr(P_k^-1 B_kp) - a_k^T B_kp a_k``, the information
    ``sum_k tr(P_k^-1 B_kp P_k^-1 B_kq)``.  ``None`` when a ``P_k`` is not
    positive definite or the value not finite.
    """
    P = np.einsum("p,kpab->kab", c, B) + 1e-12 * np.eye(3)
    sign, logdet = np.linalg.slogdet(P)
    if np.any(sign <= 0) or not np.isfinite(logdet).all():
        return None
    inv = np.linalg.inv(P)
    a = np.einsum("kab,kb->ka", inv, E)
    value = float(np.sum(logdet) + np.sum(a * E))
    IB = np.einsum("kab,kpbc->kpac", inv, B)
    grad = np.einsum("kpaa->p", IB) - np.einsum("ka,kpab,kb->p", a, B, a)
    fisher = np.einsum("kpab,kqba->pq", IB, IB)
    if not (math.isfinite(value) and np.isfinite(grad).all() and np.isfinite(fisher).all()):
        return None
    return value, grad, fisher


#: Iteration caps of the two searches (Fisher scoring over the noise, Nelder-Mead over
#: scale and drift): a fit ends within ``NOISE_ITERATIONS * BIAS_EVALUATIONS`` steps.
NOISE_ITERATIONS, BIAS_EVALUATIONS = 200, 120
#: Bounds of each noise coefficient (variance per unit).
NOISE_BOUNDS = (1e-10, 1.0)


def _scoring_step(c, grad, fisher):
    """The Fisher-scoring step, coefficients held at a bound they press against kept."""
    lo, hi = NOISE_BOUNDS
    free = ~(((c <= lo) & (grad > 0)) | ((c >= hi) & (grad < 0))) & (np.diag(fisher) > 0)
    step = np.zeros(6)
    if free.any():
        step[free] = np.linalg.lstsq(fisher[np.ix_(free, free)], -grad[free], rcond=None)[0]
    return step


def _fit_noise(E, B, start):
    """ML noise coefficients (6,) in :data:`NOISE_BOUNDS` by projected Fisher scoring.

    Each step halves until the likelihood improves; the search ends when it
    no longer does or improves by less than 1e-9 of its value (converged),
    or after :data:`NOISE_ITERATIONS` steps.  Returns ``(c, nll, converged)``.
    """
    c = np.clip(np.asarray(start, float), *NOISE_BOUNDS)
    terms = _score_terms(c, E, B)
    if terms is None:
        return c, 1e30, False
    for _ in range(NOISE_ITERATIONS):
        value, grad, fisher = terms
        step = _scoring_step(c, grad, fisher)
        for shrink in 0.5 ** np.arange(40):
            trial = np.clip(c + shrink * step, *NOISE_BOUNDS)
            new = _score_terms(trial, E, B)
            if new is not None and new[0] < value:
                break
        else:
            return c, value, True
        c, terms = trial, new
        if value - new[0] <= 1e-9 * max(1.0, abs(value)):
            return c, new[0], True
    return c, terms[0], False


class MotionFit(NamedTuple):
    """The fitted parameters, the negative log-likelihood at them and whether both searches
    converged (``False``: one stopped at its iteration cap; the best point found is kept)."""

    params: OdometryParams
    nll: float
    converged: bool = True


def fit_odometry(t, odom, truth, pairs: PosePairs, *, fit_bias: bool = True,
                 start: OdometryParams | None = None) -> MotionFit:
    """ML coefficients of :class:`OdometryParams` (see the module docstring).

    Bounded whatever the data: the scoring stops after :data:`NOISE_ITERATIONS`
    steps, Nelder-Mead after :data:`BIAS_EVALUATIONS` fits of the noise; both
    test convergence on the likelihood and the parameters (scoring: a relative
    change below 1e-9; Nelder-Mead: 0.5 in the log-likelihood, 1e-4 in scale
    and drift), never on time.  Call :func:`pairing_problem` first: on degenerate data the
    fit is bounded but meaningless.
    """
    from scipy.optimize import minimize

    start = start or OdometryParams()
    c0 = np.array([getattr(start, k) for k in NOISE_COEFFICIENTS])
    best = {"c": c0, "nll": math.inf, "scale": start.scale, "drift": start.drift}
    ok = [True]

    def inner(bias):
        scale, drift = float(bias[0]), float(bias[1])
        if not (scale > 0 and math.isfinite(drift)):
            return 1e30
        E, B = _bases(t, odom, truth, pairs, scale, drift)
        c, nll, converged = _fit_noise(E, B, best["c"])
        ok[0] &= converged
        if nll < best["nll"]:
            best.update(c=c, nll=nll, scale=scale, drift=drift)
        return nll

    if fit_bias:
        res = minimize(inner, [start.scale, start.drift], method="Nelder-Mead",
                       options={"xatol": 1e-4, "fatol": 0.5, "maxfev": BIAS_EVALUATIONS,
                                "initial_simplex": [[start.scale, start.drift],
                                                    [start.scale + 0.02, start.drift],
                                                    [start.scale, start.drift + 0.02]]})
        ok[0] &= bool(res.success)
    else:
        inner([start.scale, start.drift])
    values = dict(zip(NOISE_COEFFICIENTS, (float(v) for v in best["c"])))
    params = OdometryParams(**values, scale=best["scale"], drift=best["drift"])
    return MotionFit(params, best["nll"], ok[0])


#: Fewest consecutive known-pose pairs :func:`fit_odometry` is given.
MIN_PAIRS = 10


def pairing_problem(t, odom, truth, pairs: PosePairs) -> str | None:
    """Why the known poses cannot be fitted (one line), or ``None``.

    Too few consecutive pairs (:data:`MIN_PAIRS`); known poses that are all
    the same pose; odometry that neither moves nor advances in time between
    them; odometry chained from a known pose that ends farther than
    :data:`~lfcs.limits.MAX_COORDINATE` from the next one, or not finite
    (wrong units, a corrupt log).
    """
    from lfcs.limits import MAX_COORDINATE

    if len(pairs.i) < MIN_PAIRS:
        return f"only {len(pairs.i)} consecutive known-pose pairs (need {MIN_PAIRS})"
    known = np.asarray(truth, float)[np.union1d(pairs.i, pairs.j)]
    if not np.ptp(known, axis=0).any():
        x, y, th = (float(v) for v in known[0])
        return (f"all {len(known)} known poses are the same pose ({x:g}, {y:g}, {th:g}): "
                "nothing to fit")
    E, B = _bases(t, odom, truth, pairs, 1.0, 0.0)
    if not (np.isfinite(E).all() and np.isfinite(B).all()):
        return "the odometry chained between the known poses is not finite"
    far = float(np.abs(E[:, :2]).max())
    if far > MAX_COORDINATE:
        return (f"the odometry chained from a known pose ends {far:.3g} m from the next one "
                "(wrong unit or corrupt file?)")
    if not B.any():
        return "the odometry neither moves nor advances in time between the known poses"
    return None
