"""Weighted maximum-likelihood fit of oriented lines to scan points (§5).

Each point ``q_l`` (Eq. 11) has the covariance ``Q_l`` of Eq. 12; across a
line of angle ``alpha`` its variance is ``Q^R_l(alpha) = u^T Q_l u`` (Eq. 14).
With the points' positions along the line profiled out, the
maximum-likelihood line minimises

``J(rho, alpha) = sum (q_l . u(alpha) - rho)^2 / Q^R_l(alpha)``

(Pfister et al.).  For a fixed ``alpha`` the best ``rho`` is the weighted
mean of ``q_l . u``; ``alpha`` starts from the unweighted total-least-squares
angle and takes Fisher-scoring steps with the exact gradient, which keeps
the weights' own dependence on ``alpha`` (re-solving a weighted TLS problem
with frozen weights is biased when ``Q`` correlates along- and across-line
errors, as range noise at oblique incidence does).  The covariance of the
result is :func:`lfcs.noise.line_covariances` (Eqs. 13-18).

Every line of a scan is fitted at once: points are concatenated and line
``k`` owns ``points[offsets[k]:offsets[k+1]]``; sums use ``np.add.reduceat``.
The result is oriented as in :mod:`lfcs.geometry`: ``rho >= 0`` and
``u(alpha)`` points from the sensor (origin) to the line.
"""

from __future__ import annotations

import numpy as np

from lfcs.geometry import wrap_angle
from lfcs.noise import line_covariances

__all__ = ["fit_lines", "fit_line"]


def _initial_alpha(rel, starts):
    """Unweighted total-least-squares angle of every line (only modulo pi matters)."""
    x, y = rel[:, 0], rel[:, 1]
    sums = np.add.reduceat(np.stack([np.ones_like(x), x, y, x * x, y * y, x * y], 1),
                           starts, axis=0)
    n, mx, my = sums[:, 0], sums[:, 1] / sums[:, 0], sums[:, 2] / sums[:, 0]
    sxx, syy = sums[:, 3] / n - mx * mx, sums[:, 4] / n - my * my
    return 0.5 * np.arctan2(-2.0 * (sums[:, 5] / n - mx * my), syy - sxx)


def _scoring_step(rel, cov3, alpha, starts, counts):
    """One Fisher-scoring step on the concentrated ML objective of every line.

    ``J(alpha) = sum r^2 / q(alpha)`` with ``r = p.u - rho`` and
    ``q = u^T Q u`` (Eq. 14); ``dJ/dalpha = sum 2 r s / q - r^2 q' / q^2``
    keeps the weights' dependence on ``alpha`` (dropping it biases the
    angle when ``Q`` correlates the along- and across-line errors).

    Returns the new ``alpha`` and ``rho`` relative to each line's reference
    point (both shape (K,)).
    """
    c, s = np.cos(alpha), np.sin(alpha)
    cs, cc, ss = c * s, c * c, s * s
    trig = np.repeat(np.stack([cc, 2 * cs, ss, -2 * cs, 2 * (cc - ss), 2 * cs, c, s], 1),
                     counts, axis=0)
    q = np.einsum("ij,ij->i", cov3, trig[:, 0:3])
    dq = np.einsum("ij,ij->i", cov3, trig[:, 3:6])
    pu = rel[:, 0] * trig[:, 6] + rel[:, 1] * trig[:, 7]
    pv = rel[:, 1] * trig[:, 6] - rel[:, 0] * trig[:, 7]
    w = 1.0 / q
    g = w * w * dq
    wpv, gpu = w * pv, g * pu
    sums = np.add.reduceat(np.stack([w, w * pu, wpv, wpv * pu, wpv * pv, g, gpu, gpu * pu], 1),
                           starts, axis=0)
    sw, swu, swv, swuv, swvv, sg, sgu, sguu = sums.T
    rho = swu / sw
    grad = 2.0 * (swuv - rho * swv) - (sguu - 2.0 * rho * sgu + rho * rho * sg)
    step = -grad / (2.0 * (swvv - swv * swv / sw))
    step = np.where(np.isfinite(step), np.clip(step, -0.5, 0.5), 0.0)
    return alpha + step, np.cos(step) * rho + np.sin(step) * (swv / sw)


def fit_lines(points, point_covs, offsets, *, iterations: int = 2, alpha0=None):
    """Weighted ML fit of K lines to their points, with ``(rho, alpha)`` covariances.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Points of all lines concatenated, sensor frame, metres.
    point_covs : array_like, shape (n, 2, 2)
        Covariance of each point (Eq. 12), square metres.
    offsets : array_like of int, shape (K + 1,)
        Line ``k`` owns points ``offsets[k]:offsets[k+1]`` (at least 2 each).
    iterations : int
        Fisher-scoring steps on the ML criterion (at least 1; one step from
        the TLS start already converges to well below the noise).
    alpha0 : array_like, shape (K,), optional
        Initial angles (only modulo pi matters) instead of the unweighted
        total-least-squares ones.

    Returns
    -------
    rho : ndarray, shape (K,)
        Distances of the lines from the sensor, metres (>= 0).
    alpha : ndarray, shape (K,)
        Angles of ``u`` (sensor towards line), radians in ``[-pi, pi)``.
    cov : ndarray, shape (K, 2, 2)
        Covariance of ``(rho, alpha)`` (Eqs. 13-18); ``inf`` variances for
        lines whose points are all equal.
    """
    p = np.asarray(points, float).reshape(-1, 2)
    Q = np.asarray(point_covs, float).reshape(-1, 2, 2)
    offsets = np.asarray(offsets, dtype=np.intp)
    starts, counts = offsets[:-1], np.diff(offsets)
    if starts.size == 0:
        return np.zeros(0), np.zeros(0), np.zeros((0, 2, 2))
    if np.any(counts < 1) or offsets[-1] != p.shape[0] or offsets[0] != 0:
        raise ValueError("offsets must start at 0, end at len(points) and give each line >= 1 point")
    ref = p[starts]
    rel = p - np.repeat(ref, counts, axis=0)
    cov3 = Q.reshape(-1, 4)[:, [0, 1, 3]]
    alpha = _initial_alpha(rel, starts) if alpha0 is None else np.asarray(alpha0, float).reshape(-1)
    for _ in range(max(int(iterations), 1)):
        alpha, rho_rel = _scoring_step(rel, cov3, alpha, starts, counts)
    rho = rho_rel + ref[:, 0] * np.cos(alpha) + ref[:, 1] * np.sin(alpha)
    flip = rho < 0
    rho = np.abs(rho)
    alpha = wrap_angle(np.where(flip, alpha + np.pi, alpha))
    return rho, alpha, line_covariances(p, Q, alpha, offsets)


def fit_line(points, point_covs, *, iterations: int = 2):
    """Fit one line; see :func:`fit_lines`.

    Returns
    -------
    rho : float
        Metres.
    alpha : float
        Radians.
    cov : ndarray, shape (2, 2)
    """
    p = np.asarray(points, float).reshape(-1, 2)
    rho, alpha, cov = fit_lines(p, point_covs, [0, p.shape[0]], iterations=iterations)
    return float(rho[0]), float(alpha[0]), cov[0]
