"""Maximum-likelihood odometry noise from a log with known poses (``lfcs fit-motion``).

Between consecutive scans with known poses ``x_i`` and ``x_j`` the
odometry model is chained over every scan interval in between, as the filter
does, from ``x_i`` with zero covariance: the prediction ``x^_j`` and its
covariance ``P_j``.  With the linear noise of
:mod:`lfcs.localization.motion.odometry` ``P_j = sum_p c_p B_jp`` is linear in
the six coefficients ``c`` (the Jacobians depend only on the odometry), so
the negative log-likelihood of the errors ``e_j = x_j - x^_j``::

    L(c) = sum_j log det P_j(c) + e_j^T P_j(c)^-1 e_j

is minimized over ``log c`` directly; the systematic ``scale`` and ``drift``
(optional) by an outer Nelder-Mead search.  At the optimum the mean NEES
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
    increment,
    noise_basis,
    step_jacobians,
)

__all__ = ["PosePairs", "pose_pairs", "consecutive_nees", "nees_band", "fit_odometry",
           "MotionFit"]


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


def _bases(t, odom, truth, pairs, scale, drift):
    """Errors (K, 3) and per-coefficient covariances (K, 6, 3, 3) of every pair."""
    E = np.empty((len(pairs.i), 3))
    B = np.empty((len(pairs.i), 6, 3, 3))
    for n, (i, j) in enumerate(zip(pairs.i, pairs.j)):
        x = np.asarray(truth[i], float)
        Pb = np.zeros((6, 3, 3))
        for k in range(i, j):
            u = increment(odom[k], odom[k + 1], scale, drift)
            G, V = step_jacobians(x, u)
            basis = noise_basis(u, t[k + 1] - t[k])
            Pb = G @ Pb @ G.T + np.einsum("ab,pb,cb->pac", V, basis, V)
            c, s = math.cos(x[2]), math.sin(x[2])
            x = np.array([x[0] + c * u[0] - s * u[1], x[1] + s * u[0] + c * u[1], x[2] + u[2]])
        E[n], B[n] = _error(truth[j], x), Pb
    return E, B


def _nll(log_c, E, B):
    P = np.einsum("p,kpab->kab", np.exp(log_c), B) + 1e-12 * np.eye(3)
    sign, logdet = np.linalg.slogdet(P)
    if np.any(sign <= 0):
        return 1e30
    nees = np.einsum("ka,ka->k", E, np.linalg.solve(P, E[:, :, None])[:, :, 0])
    return float(np.sum(logdet + nees))


def _fit_noise(E, B, start):
    from scipy.optimize import minimize

    x0 = np.log(np.maximum(start, 1e-9))
    res = minimize(_nll, x0, args=(E, B), method="L-BFGS-B",
                   bounds=[(math.log(1e-10), math.log(1.0))] * 6)
    return np.exp(res.x), float(res.fun)


class MotionFit(NamedTuple):
    """The fitted parameters and the negative log-likelihood at them."""

    params: OdometryParams
    nll: float


def fit_odometry(t, odom, truth, pairs: PosePairs, *, fit_bias: bool = True,
                 start: OdometryParams | None = None) -> MotionFit:
    """ML coefficients of :class:`OdometryParams` (see the module docstring)."""
    from scipy.optimize import minimize

    start = start or OdometryParams()
    c0 = np.array([getattr(start, k) for k in NOISE_COEFFICIENTS])
    best = {}

    def inner(bias):
        scale, drift = float(bias[0]), float(bias[1])
        if scale <= 0:
            return 1e30
        E, B = _bases(t, odom, truth, pairs, scale, drift)
        c, nll = _fit_noise(E, B, best.get("c", c0))
        if nll < best.get("nll", math.inf):
            best.update(c=c, nll=nll, scale=scale, drift=drift)
        return nll

    if fit_bias:
        minimize(inner, [start.scale, start.drift], method="Nelder-Mead",
                 options={"xatol": 1e-4, "fatol": 0.5, "maxiter": 60,
                          "initial_simplex": [[start.scale, start.drift],
                                              [start.scale + 0.02, start.drift],
                                              [start.scale, start.drift + 0.02]]})
    else:
        inner([start.scale, start.drift])
    values = dict(zip(NOISE_COEFFICIENTS, (float(v) for v in best["c"])))
    params = OdometryParams(**values, scale=best["scale"], drift=best["drift"])
    return MotionFit(params, best["nll"])
