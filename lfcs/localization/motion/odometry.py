"""Odometry motion model whose variance grows linearly with the motion (``odometry``).

The odometry increment between two scans, in the frame of the first
odometry pose, is ``u = (-) o (+) o' = (dx, dy, dtheta)``; with ``d =
hypot(dx, dy)`` (metres) and ``|dtheta|`` (radians) the pose moves as
``x' = x (+) (s dx, s dy, dtheta + k d)`` (``s`` = ``scale``, ``k`` =
``drift`` in rad/m: systematic odometry errors, 1 and 0 by default) and the
increment is corrupted by zero-mean noise, independent per axis, of variance

    var(dx) = var(dy) = trans_per_m d + trans_per_rad |dtheta| + trans_per_s dt
    var(dtheta)       = rot_per_rad |dtheta| + rot_per_m d + rot_per_s dt

``P' = G P G^T + V M V^T`` with ``G = d x' / d x`` and ``V = d x' / d u``.
Because the variance is linear in distance and angle, splitting a motion
into N steps adds the same variance whatever N: the filter's confidence no
longer depends on the scan rate (the quadratic ``diff-drive`` model's
accumulated variance falls as 1/N).  ``dt`` (seconds since the previous
prediction) gives a small floor per second (wheel slip, timing jitter).

The noise defaults are, per coefficient, the larger of the two
maximum-likelihood fits without systematic terms (``lfcs fit-motion
--no-bias``) on the Freiburg intel and aces logs against their corrected
poses (rounded; ``docs/localization.md`` has the commands and the NEES they
give); ``scale`` and ``drift`` are robot-specific and default to none.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from lfcs.geometry import wrap_angle
from lfcs.localization.se2 import between, compose_jacobians
from lfcs.localization.se2 import compose_pose as _compose
from lfcs.models import StrictModel

__all__ = ["OdometryParams", "OdometryModel", "increment", "noise_basis", "increments",
           "noise_bases", "step_jacobians", "NOISE_COEFFICIENTS"]

#: The six noise coefficients, in the order of :func:`noise_basis`.
NOISE_COEFFICIENTS = ("trans_per_m", "trans_per_rad", "trans_per_s", "rot_per_rad",
                      "rot_per_m", "rot_per_s")


class OdometryParams(StrictModel):
    """Coefficients of the linear odometry noise (and systematic errors)."""

    trans_per_m: float = Field(3.3e-3, ge=0, description="position variance per metre, m^2/m")
    trans_per_rad: float = Field(2.6e-3, ge=0, description="position variance per radian "
                                                           "turned, m^2/rad")
    trans_per_s: float = Field(3.8e-4, ge=0, description="position variance per second, m^2/s")
    rot_per_rad: float = Field(2.8e-2, ge=0, description="heading variance per radian turned, "
                                                         "rad^2/rad")
    rot_per_m: float = Field(1.0e-6, ge=0, description="heading variance per metre, rad^2/m")
    rot_per_s: float = Field(5.5e-4, ge=0, description="heading variance per second, rad^2/s")
    scale: float = Field(1.0, gt=0, description="true distance per odometry distance")
    drift: float = Field(0.0, description="heading error per metre driven, rad/m (added)")
    gross_sigma_xy: float = Field(0.5, ge=0, description="std of a gross odometry error (a "
                                  "jump, a slip: the second component of the step), metres; "
                                  "0 with gross_sigma_theta_deg 0: none")
    gross_sigma_theta_deg: float = Field(10.0, ge=0, description="its heading std, degrees")
    gross_inflation: float = Field(1.0, ge=1, description="noise multiplier after a gross "
                                   "error was found (odometry that lied once lies again)")
    gross_memory_m: float = Field(2.0, ge=0, description="for this many metres driven after "
                                  "it, metres")
    reversal: bool = Field(True, description="a step with its translation's sign flipped (a "
                                             "driver reading reversing as forward) is an "
                                             "alternative too")
    reversal_memory_m: float = Field(100.0, ge=0, description="after a step whose reversed "
                                     "translation explained the scan clearly, the odometry's "
                                     "sign is suspect for this many metres driven, metres")


def increment(odom_from, odom_to, scale: float = 1.0, drift: float = 0.0) -> np.ndarray:
    """The corrected odometry increment ``(s dx, s dy, dtheta + k d)``, shape (3,)."""
    u = between(odom_from, odom_to)
    d = math.hypot(u[0], u[1])
    return np.array([scale * u[0], scale * u[1], float(wrap_angle(u[2] + drift * d))])


def noise_basis(u, dt: float) -> np.ndarray:
    """Variance of ``u``'s three axes per unit of each coefficient, shape (6, 3).

    ``M = diag(coefficients @ noise_basis(u, dt))``.
    """
    d, r, dt = math.hypot(u[0], u[1]), abs(float(u[2])), max(float(dt), 0.0)
    B = np.zeros((6, 3))
    B[0, :2], B[1, :2], B[2, :2] = d, r, dt
    B[3, 2], B[4, 2], B[5, 2] = r, d, dt
    return B


def increments(odom, scale: float = 1.0, drift: float = 0.0) -> np.ndarray:
    """:func:`increment` between each pair of consecutive odometry poses ``odom`` (N, 3):
    shape (N - 1, 3), all at once."""
    u = between(odom[:-1], odom[1:])
    d = np.hypot(u[:, 0], u[:, 1])
    return np.column_stack([scale * u[:, 0], scale * u[:, 1], wrap_angle(u[:, 2] + drift * d)])


def noise_bases(u, dt) -> np.ndarray:
    """:func:`noise_basis` of many increments ``u`` (S, 3) and intervals ``dt`` (S,) seconds:
    shape (S, 6, 3)."""
    u = np.asarray(u, float)
    d, r, dt = np.hypot(u[:, 0], u[:, 1]), np.abs(u[:, 2]), np.maximum(dt, 0.0)
    B = np.zeros((len(u), 6, 3))
    B[:, 0, :2], B[:, 1, :2], B[:, 2, :2] = d[:, None], r[:, None], dt[:, None]
    B[:, 3, 2], B[:, 4, 2], B[:, 5, 2] = r, d, dt
    return B


def step_jacobians(pose, u):
    """``G = d (pose (+) u) / d pose`` and ``V = d (pose (+) u) / d u``, each (3, 3)
    (:func:`lfcs.localization.se2.compose_jacobians`)."""
    return compose_jacobians(pose, u)


class OdometryModel:
    """The :class:`~lfcs.components.MotionModel` ``odometry`` (see the module docstring).

    ``predict`` takes ``dt`` (seconds since the previous prediction) as a
    keyword: :class:`~lfcs.localization.pipeline.Pipeline` passes it to models whose
    ``uses_dt`` is true.
    """

    uses_dt = True

    def __init__(self, params: OdometryParams | None = None):
        self.params = params or OdometryParams()
        p = self.params
        self._coef = np.array([getattr(p, k) for k in NOISE_COEFFICIENTS])
        self._distrust_m = 0.0      # metres left with the noise multiplied by gross_inflation
        self._sign_m = 0.0          # metres left with the translation's sign suspect

    def gross_error(self, name: str) -> None:
        """The pipeline found a gross error (alternative ``name`` explained the scan): the
        noise is ``gross_inflation`` times larger for the next ``gross_memory_m`` metres."""
        self._distrust_m = self.params.gross_memory_m
        if name in ("reversed", "flipped"):
            self._sign_m = self.params.reversal_memory_m

    @property
    def sign_suspect(self) -> bool:
        """Whether a reversed translation was found within the last ``reversal_memory_m``."""
        return self._sign_m > 0

    def alternatives(self, pose, cov, odom_from, odom_to, dt: float = 0.0):
        """The step's gross-error component: alternative predictions to the nominal one.

        ``[("gross", pose, cov + diag(gross^2))]`` (the nominal mean, the covariance widened by
        ``gross_sigma_xy`` and ``gross_sigma_theta_deg``) and, with ``reversal`` and a step
        that translates, ``("reversed", ...)``: the step with its translation negated, nominal
        noise widened the same way.  The pipeline tries them only when the scan disagrees with
        the nominal prediction (:mod:`lfcs.localization.realign`).

        Returns
        -------
        list of (str, ndarray (3,), ndarray (3, 3))
        """
        widen = self._gross_widening()
        out = []
        if widen.any():
            new, P = self._propagate(pose, cov, odom_from, odom_to, dt)
            out.append(("gross", new, P + widen))
        flipped = self.flipped(pose, cov, odom_from, odom_to, dt)
        if flipped is not None:
            out.append(("reversed", flipped[0], flipped[1] + widen))
        return out

    def heading_gross(self, pose, cov, odom_from, odom_to, dt: float = 0.0):
        """The gross-error component in heading alone: the nominal step, its covariance
        widened by ``gross_sigma_theta_deg`` in heading only (a turn the wheels or the
        stamps misread; the position as odometry says).  The pipeline tries it first on a
        suspect scan (:func:`lfcs.localization.realign.realign`).

        Returns
        -------
        (ndarray (3,), ndarray (3, 3)) or None
            ``None`` with ``gross_sigma_theta_deg`` 0.
        """
        widen = self._gross_widening(heading_only=True)
        if not widen.any():
            return None
        new, P = self._propagate(pose, cov, odom_from, odom_to, dt)
        return new, P + widen

    def _gross_widening(self, heading_only: bool = False) -> np.ndarray:
        """``diag(gross_sigma_xy^2, gross_sigma_xy^2, gross_sigma_theta^2)`` (3, 3), m^2 and
        rad^2; the position terms 0 with ``heading_only``."""
        p = self.params
        xy = 0.0 if heading_only else p.gross_sigma_xy ** 2
        return np.diag([xy, xy, math.radians(p.gross_sigma_theta_deg) ** 2])

    def flipped(self, pose, cov, odom_from, odom_to, dt: float = 0.0):
        """The step with its translation negated, nominal noise: the sign-flip hypothesis.

        Returns
        -------
        (ndarray (3,), ndarray (3, 3)) or None
            ``None`` without ``reversal`` or for a step that does not translate (< 1 mm).
        """
        u = between(odom_from, odom_to)
        if not self.params.reversal or math.hypot(u[0], u[1]) <= 1e-3:
            return None
        back = _compose(odom_from, (-u[0], -u[1], u[2]))
        return self._propagate(pose, cov, odom_from, back, dt)

    def predict(self, pose, cov, odom_from, odom_to, dt: float = 0.0):
        """Propagate ``pose`` (3,) and ``cov`` (3, 3) by the odometry increment.

        Returns
        -------
        pose : ndarray, shape (3,)
        cov : ndarray, shape (3, 3)
            ``G P G^T + V M V^T``, symmetric.
        """
        new, P = self._propagate(pose, cov, odom_from, odom_to, dt)
        d = math.hypot(*between(odom_from, odom_to)[:2])
        self._distrust_m, self._sign_m = self._distrust_m - d, self._sign_m - d
        return new, P

    def _propagate(self, pose, cov, odom_from, odom_to, dt):
        p = self.params
        u = increment(odom_from, odom_to, p.scale, p.drift)
        G, V = step_jacobians(pose, u)
        M = np.diag(self._coef @ noise_basis(u, dt))
        if self._distrust_m > 0:
            M *= p.gross_inflation
        x, y, th = (float(v) for v in pose)
        c, s = math.cos(th), math.sin(th)
        new = np.array([x + c * u[0] - s * u[1], y + s * u[0] + c * u[1],
                        float(wrap_angle(th + u[2]))])
        P = G @ np.asarray(cov, float) @ G.T + V @ M @ V.T
        return new, 0.5 * (P + P.T)
