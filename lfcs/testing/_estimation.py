"""Conformance checks of matchers, motion models and observation gates."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from lfcs.features import ObservedLines
from lfcs.gating import mahalanobis2
from lfcs.geometry import angle_diff, lines_to_frame, transform_points
from lfcs.linemap import LineMap
from lfcs.testing._base import check_angle, check_spd, context_kwargs, require, synthetic_linemap

__all__ = ["check_matcher", "check_motion_model", "check_gate"]


def _perfect_observations(linemap: LineMap, pose) -> tuple[ObservedLines, np.ndarray]:
    """Noise-free observations of the faces facing ``pose`` (and their map indices)."""
    rho_f, alpha_f = lines_to_frame(linemap.rho, linemap.alpha, pose)
    facing = np.flatnonzero(rho_f > 0.05)
    x, y, th = (float(v) for v in pose)
    inverse = (-(x * math.cos(th) + y * math.sin(th)), x * math.sin(th) - y * math.cos(th), -th)
    start = transform_points(linemap.start[facing], inverse)
    end = transform_points(linemap.end[facing], inverse)
    cov = np.tile(np.diag([0.02**2, 0.01**2]), (facing.size, 1, 1))
    obs = ObservedLines(rho_f[facing], alpha_f[facing], cov, np.full(facing.size, 20), start, end)
    return obs, facing


def check_matcher(component, linemap: LineMap | None = None, pose=(3.0, 2.5, 0.3),
                  pose_cov=None, *, expect_correct: bool = True) -> dict:
    """Check a :class:`~lfcs.components.Matcher`.

    Observations made without noise at ``pose`` of every face of
    ``linemap`` (default :func:`synthetic_linemap`) facing it must be
    matched as ``(obs_index, map_index)`` int arrays of equal length, each
    observation at most once, indices in range; inputs unchanged; the same
    result twice; with ``expect_correct`` every observation of a room wall
    must match its own face.

    Returns
    -------
    dict
        ``{"observed": K, "matched": M}``.
    """
    linemap = synthetic_linemap() if linemap is None else linemap
    pose = np.asarray(pose, float)
    if pose_cov is None:
        pose_cov = np.diag([0.05**2, 0.05**2, 0.02**2])
    pose_cov = np.asarray(pose_cov, float)
    obs, truth = _perfect_observations(linemap, pose)
    pose_before, cov_before = pose.copy(), pose_cov.copy()
    prepared = component.prepare(linemap)
    extra = context_kwargs(component, "match")
    if extra:  # the context of this very call: the given pose and map
        extra["context"] = replace(extra["context"], sensor_pose=pose.copy(),
                                   sensor_cov=pose_cov.copy(), linemap=linemap)
    result = component.match(prepared, obs, pose, pose_cov, **extra)
    require(component, np.array_equal(pose, pose_before) and np.array_equal(pose_cov, cov_before),
           "match() modified pose or pose_cov")
    require(component, isinstance(result, tuple) and len(result) == 2,
           "match() must return (obs_index, map_index)")
    oi, mi = (np.asarray(a) for a in result)
    require(component, oi.ndim == 1 and mi.shape == oi.shape,
           f"index arrays of shapes {oi.shape}, {mi.shape}")
    integer = np.issubdtype(oi.dtype, np.integer) and np.issubdtype(mi.dtype, np.integer)
    require(component, oi.size == 0 or integer,
           "indices must be integer arrays")
    in_range = np.all((oi >= 0) & (oi < len(obs))) and np.all((mi >= 0) & (mi < len(linemap)))
    require(component, in_range,
           "index out of range")
    require(component, np.unique(oi).size == oi.size, "an observation matched more than once")
    again = component.match(prepared, obs, pose, pose_cov, **extra)
    require(component, all(np.array_equal(a, b) for a, b in zip(result, again)),
           "two calls differ (not deterministic)")
    if expect_correct:
        walls = np.flatnonzero(linemap.lengths[truth] > 2.0)
        got = dict(zip(oi.tolist(), mi.tolist()))
        wrong = [int(truth[k]) for k in walls if got.get(int(k)) != int(truth[k])]
        require(component, not wrong,
               f"perfect observations of map lines {wrong} were not matched to them")
    return {"observed": len(obs), "matched": int(oi.size)}


def check_motion_model(component) -> dict:
    """Check a :class:`~lfcs.components.MotionModel`.

    ``predict`` must return a pose (3,) with theta in ``[-pi, pi)`` and a
    symmetric positive-definite (3, 3) covariance; starting at ``odom_from``
    it must arrive at ``odom_to``; zero motion must leave the pose unchanged
    and not shrink the covariance; inputs unchanged; deterministic.

    Returns
    -------
    dict
        ``{"cases": n}``.
    """
    cov = np.diag([0.01, 0.02, 0.003])
    cases = [((1.0, 2.0, 3.1), (1.0, 2.0, 3.1), (4.0, -1.0, 0.2)),
             ((0.0, 0.0, 0.0), (0.5, 0.1, 0.3), (0.0, 0.0, 0.0)),
             ((0.0, 0.0, 3.0), (0.0, 0.0, -3.0), (2.0, 2.0, -1.0)),
             ((2.0, 1.0, -0.5), (1.5, 1.0, -0.5), (2.0, 1.0, -0.5)),
             ((0.0, 0.0, 0.0), (1.0, 0.0, 0.5), (0.0, 0.0, 3.0))]  # crosses +pi
    for i, case in enumerate(cases):
        odom_from, odom_to, pose = (np.asarray(c, float) for c in case)
        inputs = [a.copy() for a in (pose, cov, odom_from, odom_to)]
        new_pose, new_cov = component.predict(pose, cov, odom_from, odom_to)
        after = (pose, cov, odom_from, odom_to)
        require(component, all(np.array_equal(a, b) for a, b in zip(inputs, after)),
               f"case {i}: predict() modified its inputs")
        new_pose, new_cov = np.asarray(new_pose, float), np.asarray(new_cov, float)
        require(component, new_pose.shape == (3,) and new_cov.shape == (3, 3),
               f"case {i}: shapes {new_pose.shape}, {new_cov.shape} (want (3,), (3, 3))")
        check_angle(component, new_pose[2:], f"case {i}: theta")
        check_spd(component, new_cov, f"case {i}: pose")
        again = component.predict(pose, cov, odom_from, odom_to)
        require(component, np.array_equal(again[0], new_pose) and np.array_equal(again[1], new_cov),
               f"case {i}: two calls differ (not deterministic)")
    start = np.array([1.0, 2.0, 3.1])
    moved, _ = component.predict(start, cov, start, np.array([1.5, 2.2, -3.0]))
    err = np.abs(np.r_[np.asarray(moved[:2]) - [1.5, 2.2], angle_diff(moved[2], -3.0)]).max()
    require(component, err < 1e-9,
           f"starting at odom_from did not arrive at odom_to (error {err:.3g})")
    parked = np.array([4.0, -1.0, 0.2])
    still, still_cov = component.predict(start, cov, parked, parked.copy())
    require(component, np.allclose(still, start, atol=1e-12, rtol=0), "zero motion moved the pose")
    grow = np.linalg.eigvalsh(np.asarray(still_cov) - cov).min()
    require(component, grow >= -1e-12, f"zero motion shrank the covariance (eigenvalue {grow:.3g})")
    return {"cases": len(cases) + 2}


def check_gate(component) -> dict:
    """Check an :class:`~lfcs.components.ObservationGate`.

    ``accept`` must return a bool, accept a zero innovation, reject one of a
    thousand standard deviations, be monotone along a ray (accepting ``k nu``
    implies accepting ``nu``), leave its inputs unchanged and be deterministic.

    Returns
    -------
    dict
        ``{"accepted_at_1_sigma": bool}``.
    """
    S = np.array([[0.04, 0.01], [0.01, 0.02]])
    direction = np.array([0.2, -0.1])
    ok = component.accept(np.zeros(2), S.copy())
    require(component, isinstance(ok, (bool, np.bool_)),
           f"accept() returned {type(ok).__name__}, not bool")
    require(component, bool(ok), "a zero innovation was rejected")
    nu, S_before = direction * 1000.0, S.copy()
    nu_before = nu.copy()
    require(component, not bool(component.accept(nu, S)), "an innovation of 1000 sigma was accepted")
    require(component, np.array_equal(nu, nu_before) and np.array_equal(S, S_before),
           "accept() modified its inputs")
    scales = np.geomspace(0.01, 1000.0, 40)
    answers = [bool(component.accept(direction * k, S)) for k in scales]
    require(component, answers == sorted(answers, reverse=True),
           "acceptance is not monotone in |nu|")
    require(component, answers == [bool(component.accept(direction * k, S)) for k in scales],
           "two calls differ (not deterministic)")
    one_sigma = direction / math.sqrt(mahalanobis2(direction, S))
    return {"accepted_at_1_sigma": bool(component.accept(one_sigma, S))}
