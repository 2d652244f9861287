"""Differential-drive odometry motion model (Thrun, Burgard, Fox, Sec. 5.4).

Two odometry poses ``o = (x, y, theta)`` and ``o'`` (odom frame) define the
relative motion ``(rot1, trans, rot2)``: turn by ``rot1`` towards the new
position, drive ``trans`` metres, turn by ``rot2``.  Applied to the estimate
``(x, y, theta)`` in the map frame::

    x' = x + trans cos(theta + rot1)
    y' = y + trans sin(theta + rot1)
    theta' = theta + rot1 + rot2

Each of the three motions is corrupted by zero-mean noise whose variance
grows with the motion::

    var(rot1)  = alpha1 rot1^2 + alpha2 trans^2
    var(trans) = alpha3 trans^2 + alpha4 (rot1^2 + rot2^2)
    var(rot2)  = alpha1 rot2^2 + alpha2 trans^2

(``alpha1`` rad^2/rad^2, ``alpha2`` rad^2/m^2, ``alpha3`` m^2/m^2, ``alpha4``
m^2/rad^2), and ``P' = G P G^T + V M V^T`` with the Jacobians ``G = d f /
d (x, y, theta)`` and ``V = d f / d (rot1, trans, rot2)``.  A backward
motion (``|rot1| > pi/2``) is read as driving backwards (``trans < 0``) so a
reversing robot does not turn by pi twice.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from pydantic import Field

from lfcs.geometry import angle_diff, wrap_angle
from lfcs.models import StrictModel

__all__ = ["DiffDriveParams", "DiffDriveModel", "relative_motion", "apply_motion",
           "motion_noise", "motion_jacobians"]


class DiffDriveParams(StrictModel):
    """Noise coefficients of the differential-drive odometry model."""

    alpha1: float = Field(0.05, ge=0, description="rotation noise from rotation, rad^2/rad^2")
    alpha2: float = Field(0.001, ge=0, description="rotation noise from translation, rad^2/m^2")
    alpha3: float = Field(0.01, ge=0, description="translation noise from translation, m^2/m^2")
    alpha4: float = Field(0.0001, ge=0, description="translation noise from rotation, m^2/rad^2")
    min_translation: float = Field(1e-4, ge=0,
                                   description="below this (metres) rot1 is taken as 0")


def relative_motion(odom_from, odom_to, min_translation: float = 1e-4):
    """``(rot1, trans, rot2)`` between two odometry poses.

    Parameters
    ----------
    odom_from, odom_to : array_like, shape (3,)
        Odometry poses, metres and radians.
    min_translation : float
        Translations shorter than this (metres) are a pure rotation.

    Returns
    -------
    tuple of float
        ``rot1`` (rad), ``trans`` (metres, negative when reversing), ``rot2`` (rad).
    """
    x0, y0, t0 = (float(v) for v in odom_from)
    x1, y1, t1 = (float(v) for v in odom_to)
    dx, dy = x1 - x0, y1 - y0
    trans = math.hypot(dx, dy)
    dtheta = angle_diff(t1, t0)
    if trans < min_translation:
        return 0.0, 0.0, dtheta
    rot1 = angle_diff(math.atan2(dy, dx), t0)
    if abs(rot1) > 0.5 * math.pi:           # driving backwards
        rot1, trans = wrap_angle(rot1 + math.pi), -trans
    return rot1, trans, wrap_angle(dtheta - rot1)


def apply_motion(pose, motion):
    """The pose ``(x, y, theta)`` moved by ``motion = (rot1, trans, rot2)``."""
    x, y, th = (float(v) for v in pose)
    rot1, trans, rot2 = motion
    heading = th + rot1
    return np.array([x + trans * math.cos(heading), y + trans * math.sin(heading),
                     wrap_angle(heading + rot2)])


def motion_noise(motion, params: DiffDriveParams):
    """Variances of ``(rot1, trans, rot2)``: diagonal (3, 3) matrix ``M``."""
    rot1, trans, rot2 = motion
    p = params
    t2 = trans * trans
    return np.diag([p.alpha1 * rot1 * rot1 + p.alpha2 * t2,
                    p.alpha3 * t2 + p.alpha4 * (rot1 * rot1 + rot2 * rot2),
                    p.alpha1 * rot2 * rot2 + p.alpha2 * t2])


def motion_jacobians(pose, motion):
    """Jacobians ``G = df/dx`` and ``V = df/d(rot1, trans, rot2)``, each (3, 3)."""
    th = float(pose[2])
    rot1, trans, _ = motion
    c, s = math.cos(th + rot1), math.sin(th + rot1)
    G = np.array([[1.0, 0.0, -trans * s], [0.0, 1.0, trans * c], [0.0, 0.0, 1.0]])
    V = np.array([[-trans * s, c, 0.0], [trans * c, s, 0.0], [1.0, 0.0, 1.0]])
    return G, V


class DiffDriveModel:
    """The :class:`~lfcs.components.MotionModel` of a differential drive.

    Parameters
    ----------
    params : DiffDriveParams
    """

    def __init__(self, params: DiffDriveParams | None = None):
        self.params = params or DiffDriveParams()
        p = self.params
        self._alphas = (p.alpha1, p.alpha2, p.alpha3, p.alpha4)

    def predict(self, pose, cov, odom_from, odom_to):
        """Propagate ``pose`` (3,) and ``cov`` (3, 3) by the odometry motion.

        Runs the compiled :func:`lfcs.kernels.motion.predict_kernel` (the
        same arithmetic as :func:`relative_motion`, :func:`apply_motion`,
        :func:`motion_noise` and :func:`motion_jacobians`;
        ``tests/test_motion.py`` compares them).

        Returns
        -------
        pose : ndarray, shape (3,)
        cov : ndarray, shape (3, 3)
            ``G P G^T + V M V^T``, symmetric.
        """
        a1, a2, a3, a4 = self._alphas
        o0, o1 = odom_from, odom_to
        return _predict_kernel()(float(pose[0]), float(pose[1]), float(pose[2]),
                                 np.asarray(cov, float), float(o0[0]), float(o0[1]),
                                 float(o0[2]), float(o1[0]), float(o1[1]), float(o1[2]),
                                 a1, a2, a3, a4, self.params.min_translation)


@functools.cache
def _predict_kernel():
    """:func:`lfcs.kernels.motion.predict_kernel`, imported (with numba) on first use."""
    from lfcs.kernels.motion import predict_kernel

    return predict_kernel
