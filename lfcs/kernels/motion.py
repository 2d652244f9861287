"""Compiled differential-drive odometry prediction (the kernel of :mod:`lfcs.localization.motion.diffdrive`).

:func:`predict_kernel` is :meth:`lfcs.localization.motion.diffdrive.DiffDriveModel.predict` in
scalars; ``tests/test_motion.py`` checks it against the numpy functions of
:mod:`lfcs.localization.motion.diffdrive`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lfcs.kernels.angles import wrap_angle

__all__ = ["predict_kernel"]


@njit(cache=True)
def predict_kernel(x, y, th, P, fx, fy, ft, tx, ty, tt, a1, a2, a3, a4, min_trans):
    """Odometry prediction of the pose ``(x, y, th)`` and covariance ``P`` (3, 3).

    The arithmetic of :func:`lfcs.localization.motion.diffdrive.relative_motion`,
    :func:`lfcs.localization.motion.diffdrive.apply_motion`, :func:`lfcs.localization.motion.diffdrive.motion_noise` and
    :func:`lfcs.localization.motion.diffdrive.motion_jacobians` for the odometry move ``(fx, fy,
    ft) -> (tx, ty, tt)`` (metres, radians) with the noise coefficients
    ``a1..a4`` and ``min_trans`` (metres) of
    :class:`lfcs.localization.motion.diffdrive.DiffDriveParams`.

    Returns
    -------
    pose : ndarray, shape (3,)
    cov : ndarray, shape (3, 3)
        ``G P G^T + V M V^T``, symmetric.
    """
    dx, dy = tx - fx, ty - fy
    trans = math.hypot(dx, dy)
    dtheta = wrap_angle(tt - ft)
    if trans < min_trans:
        rot1, trans, rot2 = 0.0, 0.0, dtheta
    else:
        rot1 = wrap_angle(math.atan2(dy, dx) - ft)
        if abs(rot1) > 0.5 * math.pi:           # driving backwards
            rot1, trans = wrap_angle(rot1 + math.pi), -trans
        rot2 = wrap_angle(dtheta - rot1)
    heading = th + rot1
    c, s = math.cos(heading), math.sin(heading)
    t2 = trans * trans
    m = np.array([a1 * rot1 * rot1 + a2 * t2, a3 * t2 + a4 * (rot1 * rot1 + rot2 * rot2),
                  a1 * rot2 * rot2 + a2 * t2])
    G = np.array([[1.0, 0.0, -trans * s], [0.0, 1.0, trans * c], [0.0, 0.0, 1.0]])
    V = np.array([[-trans * s, c, 0.0], [trans * c, s, 0.0], [1.0, 0.0, 1.0]])
    Pn = G @ P @ G.T
    for r in range(3):
        for q in range(3):
            Pn[r, q] += V[r, 0] * m[0] * V[q, 0] + V[r, 1] * m[1] * V[q, 1] + V[r, 2] * m[2] * V[q, 2]
    Pn = 0.5 * (Pn + Pn.T)
    pose = np.array([x + trans * c, y + trans * s, wrap_angle(heading + rot2)])
    return pose, Pn
