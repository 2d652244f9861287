"""Where the map is silent: the pose measured by the scan's lines against a key scan's.

Off the map (:mod:`lfcs.localization.monitor`: the map does not explain the scan and does
not contradict it -- a corridor the map was never built of, new walls) the filter has only
odometry, whose heading error turns into a lateral error that grows with every metre.  The
scans see the same walls, mapped or not, so the lines of a **key scan** -- the last one the
map corrected, or the first off the map -- are a map of the way from it: oriented infinite
lines, so a corridor's two walls stay the same two lines along the whole corridor.

A small filter runs on the **relative pose** ``r`` of the robot in the key scan's robot
frame: each odometry step predicts it (``r (+) u``, the step's own noise ``Q``), the scan's
lines matched to the key scan's update it, as a line-based scan matcher would.  The key
scan's lines are the ones the map did not explain, and the scan's lines used are the ones
the map did not explain either, so this information is independent of what the map gave the
key pose: the pose is ``p_k (+) r`` with covariance ``J_k P_k J_k^T + J_r S J_r^T``
(:func:`absolute_pose`), the key pose's uncertainty counted once.  A corridor's walls fix
the heading and the lateral offset; odometry alone keeps the axis.

Pure numerics: poses, covariances and line arrays in and out; metres, radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfcs.geometry import lines_from_frame, normals_from_alpha, transform_points
from lfcs.linemap import LineMap
from lfcs.localization.ekf import symmetrize
from lfcs.localization.se2 import compose, compose_jacobians

__all__ = ["KeyScan", "absolute_pose", "key_lines_map", "predict_relative", "unexplained"]


@dataclass
class KeyScan:
    """The key scan of an off-the-map stretch and the relative pose filter since it.

    Attributes
    ----------
    pose : ndarray, shape (3,)
        The key scan's robot pose (map frame) and ``P`` its covariance (3, 3).
    observed : lfcs.features.ObservedLines
        Its lines, sensor frame.
    rel, rel_cov : ndarray
        The robot's pose in the key frame (3,) and its covariance (3, 3).
    used : ndarray of int or None
        The lines of ``observed`` the map explained (left out of ``lines``).
    lines : LineMap or None
        The other lines in its robot frame (:func:`key_lines_map`), once a scan needs them.
    prepared : object
        The matcher's prepared form of ``lines``, once needed (``None``: fewer than two).
    table : ndarray or None
        ``lines`` packed for :func:`lfcs.localization.ekf.update_indexed`, once needed.
    missed : bool
        The last scan's lines did not pair with it (it was carried over that scan).
    """

    pose: np.ndarray
    P: np.ndarray
    observed: object
    rel: np.ndarray
    rel_cov: np.ndarray
    used: np.ndarray | None = None
    lines: LineMap | None = None
    prepared: object = None
    table: np.ndarray | None = None
    missed: bool = False


def unexplained(observed, used):
    """The lines of ``observed`` (:class:`~lfcs.features.ObservedLines`) not in ``used``
    (indices of those the map explained; ``None``: none)."""
    if used is None:
        return observed
    keep = np.ones(len(observed), bool)
    keep[used] = False
    return observed.select(keep)


def key_lines_map(observed, offset=(0.0, 0.0, 0.0)) -> LineMap:
    """A scan's lines as a map in its robot frame.

    Parameters
    ----------
    observed : lfcs.features.ObservedLines
        K lines, sensor frame.
    offset : array_like, shape (3,)
        Sensor pose on the robot (metres, radians).

    Returns
    -------
    LineMap
        K faces in the robot frame, free space towards the sensor, with the lines'
        covariance carried through the offset (``rho_r = rho_s + o . u(alpha_r)``).
    """
    offset = np.asarray(offset, float)
    rho, alpha = lines_from_frame(observed.rho, observed.alpha, offset)
    lever = -offset[0] * np.sin(alpha) + offset[1] * np.cos(alpha)   # d rho_r / d alpha
    jac = np.zeros((len(rho), 2, 2))
    jac[:, 0, 0] = jac[:, 1, 1] = 1.0
    jac[:, 0, 1] = lever
    cov = jac @ np.asarray(observed.covariance, float) @ np.transpose(jac, (0, 2, 1))
    return LineMap.from_faces(transform_points(observed.start, offset),
                              transform_points(observed.end, offset),
                              normals_from_alpha(alpha), covariance=cov)


def predict_relative(rel, rel_cov, step, step_cov):
    """The relative pose after one odometry step.

    Parameters
    ----------
    rel, rel_cov : array_like
        The pose in the key frame (3,) and its covariance (3, 3).
    step : array_like, shape (3,)
        The step in the robot frame of its start (the motion model's mean).
    step_cov : array_like, shape (3, 3)
        The step's own noise, in that frame.

    Returns
    -------
    rel, rel_cov : ndarray
        ``rel (+) step`` and ``J_r S J_r^T + J_u Q J_u^T``.
    """
    J_r, J_u = compose_jacobians(rel, step)
    cov = J_r @ np.asarray(rel_cov, float) @ J_r.T + J_u @ np.asarray(step_cov, float) @ J_u.T
    return compose(rel, step), symmetrize(cov)


def absolute_pose(key: KeyScan, rel, rel_cov):
    """The map-frame pose (3,) and covariance (3, 3) of ``key.pose (+) rel``."""
    J_k, J_r = compose_jacobians(key.pose, rel)
    P = J_k @ key.P @ J_k.T + J_r @ np.asarray(rel_cov, float) @ J_r.T
    return compose(key.pose, rel), symmetrize(P)
