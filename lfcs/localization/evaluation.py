"""Trajectory scores: the Freiburg relation metric and errors against a truth trajectory.

Relation metric (Kümmerle et al., "On measuring the accuracy of SLAM
algorithms", Auton. Robots 27(4), 2009): for every relation ``(t1, t2,
d)`` -- ``d`` the true pose of the scan at ``t2`` in the frame of the scan
at ``t1`` -- the estimated relation is ``e12 = (-) x(t1) (+) x(t2)`` and its
error ``eps = (-) d (+) e12``; the scores are the mean, standard deviation
and maximum of ``|eps_xy|`` (metres) and ``|eps_theta|`` (degrees) over the
relations whose two stamps are both in the trajectory (within a tolerance) on
rows that may be scored: a relation with an end on a row that was not tracked
(``lfcs run --global`` before confirmation, or lost) is counted apart, not
scored (a pose the filter did not vouch for says nothing of its accuracy).

Against a truth trajectory: poses paired by time, the estimate rigidly
aligned to the truth (2D Kabsch / Umeyama without scale, least squares on
positions), the absolute trajectory error (ATE) of the aligned positions and
headings, and the relative pose error (RPE) between consecutive paired
poses; or, when the estimate is in the truth's frame already (a simulated
run started at the true pose), the plain per-scan errors (:func:`pose_errors`).
Pure: arrays in, numbers out.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from lfcs.geometry import angle_diff, wrap_angle
from lfcs.localization.mapbuild.posematch import match_by_time
from lfcs.localization.se2 import between, compose

__all__ = ["RelationErrors", "relation_errors", "relations_within", "status_spans", "summarize",
           "rigid_alignment", "absolute_errors", "relative_errors", "pose_errors"]


class RelationErrors(NamedTuple):
    """Per relation (N,): ``trans`` metres and ``rot`` radians (NaN when ``~used``), ``used``
    (scored), ``untracked`` (both stamps in the trajectory but a row not tracked: not
    scored) and ``t`` (the relation's ``t1``, seconds)."""

    trans: np.ndarray
    rot: np.ndarray
    used: np.ndarray
    t: np.ndarray
    untracked: np.ndarray


def relation_errors(t, poses, t1, t2, relation, tolerance: float = 1e-3,
                    tracked=None) -> RelationErrors:
    """Errors of the estimated trajectory on each relation.

    Parameters
    ----------
    t : array_like, shape (M,)
        Trajectory stamps, seconds, non-decreasing.
    poses : array_like, shape (M, 3)
        Estimated poses (metres, radians).
    t1, t2 : array_like, shape (N,)
        Relation stamps, seconds.
    relation : array_like, shape (N, 3)
        True pose of ``t2`` in the frame of ``t1``.
    tolerance : float
        Largest stamp difference to pair a relation stamp with a pose, seconds.
    tracked : array_like of bool, shape (M,), optional
        Rows that may be scored (the tracked ones); default every row.  A
        relation with an end on another row is ``untracked``, not scored.
    """
    poses = np.asarray(poses, float).reshape(-1, 3)
    i1 = match_by_time(t1, t, 0.0, tolerance)
    i2 = match_by_time(t2, t, 0.0, tolerance)
    paired = (i1 >= 0) & (i2 >= 0)
    ok = np.ones(len(poses), bool) if tracked is None else np.asarray(tracked, bool)
    untracked = np.zeros_like(paired)
    if paired.any():
        untracked[paired] = ~(ok[i1[paired]] & ok[i2[paired]])
    used = paired & ~untracked
    n = used.shape[0]
    trans, rot = np.full(n, np.nan), np.full(n, np.nan)
    if used.any():
        est = between(poses[i1[used]], poses[i2[used]])
        err = between(np.asarray(relation, float)[used], est)
        trans[used] = np.hypot(err[:, 0], err[:, 1])
        rot[used] = np.abs(err[:, 2])
    return RelationErrors(trans, rot, used, np.asarray(t1, float), untracked)


def relations_within(t1, t2, start: float = -math.inf, end: float = math.inf) -> np.ndarray:
    """Boolean mask (N,) of the relations whose two stamps lie in ``[start, end]`` seconds
    (the split-map protocol scores the relations of the scans that did not build the map)."""
    t1, t2 = np.asarray(t1, float), np.asarray(t2, float)
    return (np.minimum(t1, t2) >= start) & (np.maximum(t1, t2) <= end)


def status_spans(t, status):
    """Runs of equal status: ``[(status, t_first, t_last, rows), ...]`` in time order
    (``t`` seconds (M,), ``status`` (M,) str)."""
    status = np.asarray(status)
    if not len(status):
        return []
    cut = np.flatnonzero(status[1:] != status[:-1]) + 1
    starts, ends = np.r_[0, cut], np.r_[cut, len(status)]
    return [(str(status[a]), float(t[a]), float(t[b - 1]), int(b - a))
            for a, b in zip(starts, ends)]


def summarize(values) -> dict:
    """``mean``, ``std`` (population), ``max`` and ``rmse`` of the finite values (NaN if none)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if not v.size:
        return {"mean": math.nan, "std": math.nan, "max": math.nan, "rmse": math.nan}
    return {"mean": float(v.mean()), "std": float(v.std()), "max": float(v.max()),
            "rmse": float(math.sqrt(float(np.mean(v * v))))}


def rigid_alignment(est_xy, truth_xy) -> np.ndarray:
    """The transform ``(x, y, theta)`` best mapping ``est_xy`` onto ``truth_xy`` (N, 2).

    Least squares over rotations and translations (no scale), by the SVD of
    the cross-covariance (Kabsch).
    """
    a, b = np.asarray(est_xy, float), np.asarray(truth_xy, float)
    ca, cb = a.mean(0), b.mean(0)
    H = (a - ca).T @ (b - cb)
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0
    R = Vt.T @ np.diag([1.0, d]) @ U.T
    tr = cb - R @ ca
    return np.array([tr[0], tr[1], math.atan2(R[1, 0], R[0, 0])])


def absolute_errors(est, truth):
    """ATE after rigid alignment.

    Parameters
    ----------
    est, truth : array_like, shape (N, 3)
        Paired poses.

    Returns
    -------
    trans : ndarray, shape (N,)
        Position error after alignment, metres.
    rot : ndarray, shape (N,)
        Heading error after alignment, radians (absolute).
    transform : ndarray, shape (3,)
        The alignment applied to ``est``.
    """
    est, truth = np.asarray(est, float), np.asarray(truth, float)
    T = rigid_alignment(est[:, :2], truth[:, :2])
    aligned = compose(np.broadcast_to(T, est.shape), est)
    d = aligned - truth
    return np.hypot(d[:, 0], d[:, 1]), np.abs(wrap_angle(d[:, 2])), T


def relative_errors(est, truth):
    """RPE between consecutive paired poses: ``(trans (N-1,) m, rot (N-1,) rad)``."""
    est, truth = np.asarray(est, float), np.asarray(truth, float)
    if len(est) < 2:
        return np.zeros(0), np.zeros(0)
    err = between(between(truth[:-1], truth[1:]), between(est[:-1], est[1:]))
    return np.hypot(err[:, 0], err[:, 1]), np.abs(err[:, 2])


def pose_errors(estimates, truth) -> np.ndarray:
    """Absolute errors ``|dx|, |dy|, |dtheta|`` (m, m, rad) of estimates at the truth's
    times, no alignment, shape (S, 3).

    Parameters
    ----------
    estimates : iterable of Estimate
        Anything with ``t``, ``x``, ``y``, ``theta``.
    truth : mapping
        Time (s) -> ``(x, y, theta)``, holding every estimate's time.
    """
    rows = []
    for e in estimates:
        x, y, th = truth[e.t]
        rows.append((abs(e.x - x), abs(e.y - y), abs(float(angle_diff(e.theta, th)))))
    return np.array(rows, float).reshape(-1, 3)
