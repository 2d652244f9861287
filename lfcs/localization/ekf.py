"""Extended Kalman filter of the planar pose ``(x, y, theta)`` with line updates.

Functional, filterpy style: every function takes arrays and returns new
arrays (inputs are never modified).

* :func:`predict` -- the Time Update ``x' = f(x)``, ``P' = F P F^T + Q``.
* :func:`update` -- the Measurement Update in **Joseph form**
  ``P' = (I - K H) P (I - K H)^T + K R K^T``, which stays symmetric positive
  (semi)definite for any gain, unlike ``(I - K H) P``.
* :func:`update_lines` -- the paper's still-pose scheme (Sec. 5): every
  matched line of one scan corrects the pose, one after the other
  (``"sequential"``, each line predicted from the pose the previous one
  left) or all at once (``"batch"``).

The line measurement model is Eq. 7 of the paper expressed by
:func:`lfcs.geometry.lines_to_frame` at the sensor pose: ``h(x) = (rho -
s_x cos alpha - s_y sin alpha, alpha - s_theta)`` with the sensor pose
``s = x (+) offset``; its Jacobian is Eq. 8 (``[n^T, 0; 0, 0, -1]`` for a
sensor at the robot origin).  The map line's own covariance enters through
``J Sigma_map J^T`` with ``J = d h / d(rho, alpha)``, so the measurement
noise of a line is ``R_obs + J Sigma_map J^T``.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from lfcs.gating import mahalanobis2, mahalanobis2_2x2
from lfcs.geometry import frozen_array, lines_to_frame, lines_to_frame_jacobians, wrap_angle

__all__ = [
    "predict",
    "update",
    "symmetrize",
    "sensor_pose",
    "line_predictions",
    "line_residual",
    "LineUpdate",
    "update_lines",
    "update_indexed",
    "update_matched",
    "line_table",
]


def symmetrize(P):
    """``(P + P^T) / 2``: removes round-off asymmetry."""
    P = np.asarray(P, float)
    return 0.5 * (P + np.swapaxes(P, -1, -2))


def predict(x, P, F, Q, fx=None):
    """Time Update.

    Parameters
    ----------
    x : array_like, shape (n,)
        State.
    P : array_like, shape (n, n)
        State covariance.
    F : array_like, shape (n, n)
        Jacobian of the process model at ``x``.
    Q : array_like, shape (n, n)
        Process noise covariance (already mapped to the state space).
    fx : array_like, shape (n,), optional
        The propagated mean of a nonlinear model; default the linear ``F x``.

    Returns
    -------
    x_pred : ndarray, shape (n,)
    P_pred : ndarray, shape (n, n)
        ``F P F^T + Q``, symmetrized.
    """
    F = np.asarray(F, float)
    x_pred = F @ np.asarray(x, float) if fx is None else np.array(fx, float)
    return x_pred, symmetrize(F @ np.asarray(P, float) @ F.T + np.asarray(Q, float))


def update(x, P, z, R, H, residual_fn=None, hx=None):
    """Measurement Update in Joseph form.

    Parameters
    ----------
    x : array_like, shape (n,)
    P : array_like, shape (n, n)
    z : array_like, shape (m,)
        Measurement.
    R : array_like, shape (m, m)
        Measurement noise covariance.
    H : array_like, shape (m, n)
        Measurement Jacobian at ``x``.
    residual_fn : callable, optional
        ``residual_fn(z, hx) -> nu``; default ``z - hx`` (wrap angles here).
    hx : array_like, shape (m,), optional
        Predicted measurement; default the linear ``H x``.

    Returns
    -------
    x_new : ndarray, shape (n,)
    P_new : ndarray, shape (n, n)
    nu : ndarray, shape (m,)
        Innovation.
    S : ndarray, shape (m, m)
        Innovation covariance ``H P H^T + R``.
    """
    x, P = np.asarray(x, float), np.asarray(P, float)
    z, R, H = np.asarray(z, float), np.asarray(R, float), np.asarray(H, float)
    hx = H @ x if hx is None else np.asarray(hx, float)
    nu = z - hx if residual_fn is None else np.asarray(residual_fn(z, hx), float)
    PHt = P @ H.T
    S = symmetrize(H @ PHt + R)
    K = np.linalg.solve(S, PHt.T).T          # K = P H^T S^-1 (S symmetric)
    A = np.eye(x.shape[0]) - K @ H
    # Joseph form: symmetric PSD whatever K is; equals (I - K H) P for the optimal K.
    P_new = symmetrize(A @ P @ A.T + K @ R @ K.T)
    return x + K @ nu, P_new, nu, S


def sensor_pose(x, offset=(0.0, 0.0, 0.0)):
    """Pose of a sensor mounted at ``offset`` on the robot at ``x``.

    Parameters
    ----------
    x : array_like, shape (3,)
        Robot pose in the map, metres and radians.
    offset : array_like, shape (3,)
        Sensor pose in the robot frame.

    Returns
    -------
    pose : ndarray, shape (3,)
        ``x (+) offset``.
    jacobian : ndarray, shape (3, 3)
        ``d pose / d x``.
    """
    px, py, th = (float(v) for v in x)
    ox, oy, ot = (float(v) for v in offset)
    c, s = math.cos(th), math.sin(th)
    pose = np.array([px + c * ox - s * oy, py + s * ox + c * oy, wrap_angle(th + ot)])
    jac = np.array([[1.0, 0.0, -s * ox - c * oy], [0.0, 1.0, c * ox - s * oy], [0.0, 0.0, 1.0]])
    return pose, jac


def line_predictions(x, map_rho, map_alpha, offset=(0.0, 0.0, 0.0)):
    """Expected measurements of map lines and their Jacobians (Eqs. 7-8).

    Parameters
    ----------
    x : array_like, shape (3,)
        Robot pose.
    map_rho, map_alpha : array_like, shape (M,)
        Map lines, map frame.
    offset : array_like, shape (3,)
        Sensor pose on the robot.

    Returns
    -------
    h : ndarray, shape (M, 2)
        ``(rho_f, alpha_f)`` in the sensor frame.
    H : ndarray, shape (M, 2, 3)
        ``d h / d x`` (robot pose).
    J : ndarray, shape (M, 2, 2)
        ``d h / d (rho, alpha)`` (map line).
    """
    pose, jac = sensor_pose(x, offset)
    rho_f, alpha_f = lines_to_frame(map_rho, map_alpha, pose)
    H_sensor, J = lines_to_frame_jacobians(np.asarray(map_alpha, float), pose)
    return np.stack([rho_f, alpha_f], axis=-1), H_sensor @ jac, J


def line_residual(z, hz):
    """Innovation of ``(rho, alpha)`` pairs: difference with the angle wrapped.

    Works on shape (..., 2) and on flat stacks ``(rho_0, alpha_0, rho_1, ...)``.
    """
    nu = np.asarray(z, float) - np.asarray(hz, float)
    flat = nu.reshape(-1, 2).copy()
    flat[:, 1] = wrap_angle(flat[:, 1])
    return flat.reshape(nu.shape)


class LineUpdate(NamedTuple):
    """Result of :func:`update_lines`.

    Attributes
    ----------
    x : ndarray, shape (3,)
        Updated pose.
    P : ndarray, shape (3, 3)
        Updated covariance.
    accepted : ndarray of bool, shape (K,)
        Lines the gate let through (and that updated the pose).
    d2 : ndarray, shape (K,)
        Squared Mahalanobis distance of each line's innovation (sequential:
        against the pose the previous lines left; batch: against the prior).
    nis : float
        Normalized innovation squared of all K lines (sum of the sequential
        ``d2``; the joint quadratic form in batch mode), chi-square with
        ``2 K`` dof under the model.
    """

    x: np.ndarray
    P: np.ndarray
    accepted: np.ndarray
    d2: np.ndarray
    nis: float


def update_lines(x, P, z, R, map_rho, map_alpha, map_cov=None, *, offset=(0.0, 0.0, 0.0),
                 mode: str = "sequential", threshold: float = math.inf, accept=None):
    """Correct the pose with K matched lines of one scan at a still pose.

    Parameters
    ----------
    x : array_like, shape (3,)
    P : array_like, shape (3, 3)
    z : array_like, shape (K, 2)
        Observed ``(rho, alpha)`` in the sensor frame.
    R : array_like, shape (K, 2, 2)
        Their covariances.
    map_rho, map_alpha : array_like, shape (K,)
        The matched map lines (map frame).
    map_cov : array_like, shape (K, 2, 2), optional
        Map line covariances (default zero).
    offset : array_like, shape (3,)
        Sensor pose on the robot.
    mode : {"sequential", "batch"}
    threshold : float
        Gate on each line's squared Mahalanobis distance (``inf``: no gate).
    accept : callable, optional
        ``accept(nu, S) -> bool``, a gate object's test, used instead of
        ``threshold`` when given.

    Returns
    -------
    LineUpdate
    """
    z = np.asarray(z, float).reshape(-1, 2)
    R = np.asarray(R, float).reshape(-1, 2, 2)
    map_rho = np.asarray(map_rho, float).reshape(-1)
    map_alpha = np.asarray(map_alpha, float).reshape(-1)
    map_cov = np.zeros((z.shape[0], 2, 2)) if map_cov is None else np.asarray(map_cov, float)
    if mode == "sequential":
        return _sequential(x, P, z, R, map_rho, map_alpha, map_cov, offset, threshold, accept)
    if mode == "batch":
        return _batch(x, P, z, R, map_rho, map_alpha, map_cov, offset, threshold, accept)
    raise ValueError(f"mode must be 'sequential' or 'batch', not {mode!r}")


def _batch(x, P, z, R, map_rho, map_alpha, map_cov, offset, threshold, accept):
    """All lines in one Joseph update; each line gated against the prior."""
    x, P = np.asarray(x, float), np.asarray(P, float)
    k = z.shape[0]
    if k == 0:
        return LineUpdate(x.copy(), P.copy(), np.zeros(0, bool), np.zeros(0), 0.0)
    h, H, J = line_predictions(x, map_rho, map_alpha, offset)
    R_tot = R + J @ map_cov @ np.swapaxes(J, 1, 2)
    S_each = H @ P @ H.transpose(0, 2, 1) + R_tot
    nu_each = line_residual(z, h)
    d2 = mahalanobis2_2x2(nu_each, S_each)
    if accept is None:
        ok = d2 <= threshold
    else:
        ok = np.array([bool(accept(nu_each[i], S_each[i])) for i in range(k)], bool)
    H_all, R_all = H.reshape(-1, 3), _block_diag(R_tot)
    nis = float(mahalanobis2(nu_each.reshape(-1), H_all @ P @ H_all.T + R_all))
    if not ok.any():
        return LineUpdate(x.copy(), P.copy(), ok, d2, nis)
    sel = np.repeat(ok, 2)
    x_new, P_new, _, _ = update(x, P, z.reshape(-1)[sel], R_all[np.ix_(sel, sel)], H_all[sel],
                                residual_fn=line_residual, hx=h.reshape(-1)[sel])
    x_new[2] = wrap_angle(x_new[2])
    return LineUpdate(x_new, P_new, ok, d2, nis)


def _block_diag(blocks):
    """Block-diagonal (2K, 2K) matrix of K (2, 2) blocks."""
    k = blocks.shape[0]
    out = np.zeros((2 * k, 2 * k))
    idx = np.arange(k) * 2
    for r in range(2):
        for c in range(2):
            out[idx + r, idx + c] = blocks[:, r, c]
    return out


def _sequential(x, P, z, R, map_rho, map_alpha, map_cov, offset, threshold, accept):
    """One Joseph update per line, in order (compiled kernel, or generic with ``accept``)."""
    if accept is not None:
        return _sequential_generic(x, P, z, R, map_rho, map_alpha, map_cov, offset, accept)
    idx = np.arange(z.shape[0])
    return update_indexed(x, P, np.ascontiguousarray(z[:, 0]), np.ascontiguousarray(z[:, 1]), R,
                          idx, line_table(map_rho, map_alpha, map_cov), idx, offset=offset,
                          threshold=threshold)


def _sequential_generic(x, P, z, R, map_rho, map_alpha, map_cov, offset, accept):
    """The sequential scheme with :func:`update`, asking ``accept(nu, S)`` per line."""
    x, P = np.array(x, float), np.array(P, float)
    k = z.shape[0]
    accepted, d2 = np.zeros(k, bool), np.zeros(k)
    for i in range(k):
        h, H, J = line_predictions(x, map_rho[i:i + 1], map_alpha[i:i + 1], offset)
        R_tot = R[i] + J[0] @ map_cov[i] @ J[0].T
        nu = line_residual(z[i], h[0])
        S = H[0] @ P @ H[0].T + R_tot
        d2[i] = float(nu @ np.linalg.solve(S, nu))
        if not accept(nu, S):
            continue
        accepted[i] = True
        x, P, _, _ = update(x, P, z[i], R_tot, H[0], residual_fn=line_residual, hx=h[0])
        x[2] = wrap_angle(x[2])
    return LineUpdate(x, P, accepted, d2, float(d2.sum()))


def update_matched(x, P, observed, oi, mi, map_rho, map_alpha, map_cov, *,
                   offset=(0.0, 0.0, 0.0), mode="sequential", threshold=None, accept=None):
    """:func:`update_lines` on matched pairs (observed ``oi``, map ``mi``) of a scan.

    Sequential updates take the most precise observed line first (smallest ``det`` of its
    covariance); ``threshold`` (a chi-square bound) gates, else ``accept(nu, S)``.

    Returns
    -------
    oi, mi : ndarray of int
        The pairs in the order they were applied.
    update : LineUpdate
    """
    if mode == "sequential" and len(oi) > 1:
        C = observed.covariance[oi]
        order = np.argsort(C[:, 0, 0] * C[:, 1, 1] - C[:, 0, 1] ** 2, kind="stable")
        oi, mi = oi[order], mi[order]
    z = np.stack([observed.rho[oi], observed.alpha[oi]], axis=1)
    up = update_lines(x, P, z, observed.covariance[oi], map_rho[mi], map_alpha[mi], map_cov[mi],
                      offset=offset, mode=mode,
                      threshold=math.inf if threshold is None else float(threshold),
                      accept=None if threshold is not None else accept)
    return oi, mi, up


def line_table(map_rho, map_alpha, map_cov=None):
    """Map lines packed for :func:`update_indexed`: ``(M, 5)`` rows
    ``rho, alpha, Sigma_rr, Sigma_ra, Sigma_aa``."""
    rho = np.asarray(map_rho, float).reshape(-1)
    cov = np.zeros((rho.shape[0], 2, 2)) if map_cov is None else np.asarray(map_cov, float)
    return np.ascontiguousarray(np.column_stack([rho, np.asarray(map_alpha, float).reshape(-1),
                                                 cov[:, 0, 0], cov[:, 0, 1], cov[:, 1, 1]]))


def update_indexed(x, P, obs_rho, obs_alpha, obs_cov, obs_index, map_table, map_index, *,
                   offset=(0.0, 0.0, 0.0), threshold: float = math.inf,
                   precise_first: bool = False):
    """Sequential line updates of matched pairs, without copying the matched rows.

    Pair ``m`` is observed line ``obs_index[m]`` (arrays ``obs_*``, sensor
    frame) with map line ``map_index[m]`` (rows of ``map_table`` from
    :func:`line_table`, map frame).  Same result as ``update_lines(...,
    mode="sequential", threshold=...)`` on the gathered rows; the arithmetic
    runs in the compiled :func:`lfcs.kernels.ekf.sequential_kernel`
    (``tests/test_ekf.py`` checks it against :func:`update`).
    ``precise_first`` processes the pairs by increasing ``det`` of the
    observed covariance (the results stay in pair order).

    Returns
    -------
    LineUpdate
    """
    settings = np.empty(5)
    settings[:3] = offset
    settings[3] = threshold
    settings[4] = 1.0 if precise_first else 0.0
    xs, Ps, acc, d2, nis = _sequential_kernel()(np.asarray(x, float), np.asarray(P, float),
                                                frozen_array(obs_rho), frozen_array(obs_alpha),
                                                frozen_array(obs_cov), obs_index,
                                                map_table, map_index, settings)
    return LineUpdate(xs, Ps, acc, d2, nis)


@functools.cache
def _sequential_kernel():
    """:func:`lfcs.kernels.ekf.sequential_kernel`, imported (with numba) on first use."""
    from lfcs.kernels.ekf import sequential_kernel

    return sequential_kernel
