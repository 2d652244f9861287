"""How far the odometry can have carried a lost track (pure numerics; metres).

While the track is tracked its pose and covariance are the **anchor**; once it is
lost the odometry's path length since then is summed (translation between the
odometry poses of consecutive scans, whatever its sign or heading).  A position is
**within reach** when it lies within ``factor`` times that path length, plus
``sigmas`` standard deviations of the anchor's position (its covariance's major axis),
of the anchor.  ``factor = 2`` covers the odometry lies of issue 19's classes: a driver
that reads reversing as forward motion puts the robot up to twice the distance driven
from where the odometry says, a scale error does less, a slip or a bump is a jump the
path length already counts.  Beyond reach, the robot was carried (a kidnap) or the
hypothesis is a look-alike: :mod:`lfcs.localization.recovery.recover` then asks for
more evidence before it jumps there.  Without an anchor (a run started with
``--global``, nothing tracked yet) everything is within reach.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["OdometricReach"]


class OdometricReach:
    """The anchor of a track and the odometry path driven since (see the module docstring).

    Parameters
    ----------
    factor : float
        Reach per metre driven (``inf``: no bound).
    sigmas : float
        Standard deviations of the anchor's position added to the reach.
    """

    def __init__(self, factor: float = 2.0, sigmas: float = 3.0):
        self.factor, self.sigmas = float(factor), float(sigmas)
        self.position = None            # (2,) metres, the anchor; None: no anchor
        self._P = np.zeros((2, 2))      # its position covariance, m^2
        self.travel = 0.0               # metres driven since the anchor
        self._last = None               # the last odometry pose seen

    def anchor(self, pose, P, odom) -> None:
        """The track is tracked at ``pose`` (3,) with covariance ``P`` (3, 3): the new anchor;
        ``odom`` (3,) or None is the scan's odometry pose."""
        self.position = np.array(pose, float)[:2]
        self._P = np.array(P, float)[:2, :2]      # its radius is worked out when needed
        self.travel = 0.0
        self._last = None if odom is None else np.array(odom, float)

    def drive(self, odom) -> None:
        """One more scan while lost: add the odometry's translation since the last one."""
        if odom is None:
            return
        odom = np.array(odom, float)
        if self._last is not None:
            self.travel += math.hypot(*(odom[:2] - self._last[:2]))
        self._last = odom

    @property
    def radius(self) -> float:
        """The reach, metres (``inf`` without an anchor)."""
        if self.position is None or math.isinf(self.factor):
            return math.inf
        major = max(float(np.linalg.eigvalsh(self._P)[-1]), 0.0)
        return self.factor * self.travel + self.sigmas * math.sqrt(major)

    def within(self, positions) -> np.ndarray:
        """Whether each position (N, 2), metres, is within reach (N,) of bool."""
        positions = np.asarray(positions, float).reshape(-1, 2)
        radius = self.radius
        if math.isinf(radius):
            return np.ones(len(positions), bool)
        return np.hypot(*(positions - self.position).T) <= radius
