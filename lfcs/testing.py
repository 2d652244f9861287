"""Conformance kit: check that a component honours its contract.

A plugin author's tests call these on their component (see docs/plugins.md)::

    from lfcs.testing import check_line_extractor

    def test_my_extractor_conforms():
        check_line_extractor(MyExtractor(MyParams(seed=1)))

Each ``check_*`` function exercises a component of one kind of
:mod:`lfcs.components` on inputs the kit makes (or that you pass), and
raises :class:`AssertionError` with a message naming the component and the
broken rule: shapes, units (angles in ``[-pi, pi)``, ``rho >= 0``), finite
values, symmetric positive-definite covariances, inputs left unmodified
(compared with copies) and determinism (two calls give identical results, so
randomised components must seed their generator per call from a parameter).
Each returns a small summary (counts) for the test to report or check.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np

from .errors import InputError
from .features import ObservedLines
from .geometry import angle_diff, lines_to_frame, transform_points
from .linemap import LineMap
from .plan import FACES, Plan, PlanReadOptions
from .scan import LaserScan, OdometryEvent, ScanEvent

__all__ = ["synthetic_scans", "synthetic_linemap", "check_line_extractor", "check_scan_filter",
           "check_log_reader", "check_matcher", "check_motion_model", "check_gate",
           "check_plan_reader"]

_TAU = 2.0 * math.pi


def _fail(component, problem: str):
    raise AssertionError(f"{type(component).__name__}: {problem}")


def _check(component, condition, problem: str):
    if not bool(condition):
        _fail(component, problem)


# ------------------------------------------------------------------ inputs
def synthetic_linemap() -> LineMap:
    """A 10 m x 8 m room with one square pillar (free space inside the room)."""
    from .simulate import room_map

    return room_map(10.0, 8.0, pillars=((6.5, 5.0, 0.6),))


def synthetic_scans(seed: int = 0) -> dict[str, LaserScan]:
    """Scans every component should survive, by name.

    ``room`` (181 beams, 180 deg, paper noise), ``room-360`` (720 beams from
    ``-pi``: lines cross the seam), ``nan-laden`` (a third of the beams NaN,
    0 or inf), ``single-wall`` (noise-free, one wall 2 m ahead),
    ``no-returns`` (every beam invalid) and ``three-beams``.  All carry a
    ``time_increment`` so de-skewing filters have work to do.
    """
    from .simulate import raycast

    rng = np.random.default_rng(seed)
    room = synthetic_linemap()
    pose = (3.0, 2.5, 0.3)
    scans = {
        "room": raycast(room, pose, rng=rng, range_max=30.0),
        "room-360": raycast(room, pose, n_beams=720, angle_min=-math.pi,
                            angle_increment=_TAU / 720, rng=rng),
    }
    messy = scans["room"].ranges.copy()
    picks = rng.choice(messy.size, messy.size // 3, replace=False)
    messy[picks] = rng.choice([np.nan, 0.0, np.inf], picks.size)
    scans["nan-laden"] = scans["room"].with_ranges(messy)
    wall = LineMap.from_faces([[2.0, -20.0]], [[2.0, 20.0]], [[-1.0, 0.0]])
    scans["single-wall"] = raycast(wall, (0.0, 0.0, 0.0), noise=None, range_max=30.0)
    scans["no-returns"] = LaserScan(np.full(181, np.nan), -math.pi / 2, math.pi / 180, 0.0, 30.0)
    scans["three-beams"] = LaserScan([2.0, 2.0, 2.0], -0.01, 0.01, 0.0, 30.0)
    return {k: _timed(s, 1.0 / 75 / max(len(s), 1)) for k, s in scans.items()}


def _timed(scan: LaserScan, time_increment: float) -> LaserScan:
    return LaserScan(scan.ranges, scan.angle_min, scan.angle_increment, scan.range_min,
                     scan.range_max, scan.stamp, time_increment)


def _scan_list(scans):
    if scans is None:
        return list(synthetic_scans().items())
    if isinstance(scans, dict):
        return list(scans.items())
    return [(f"scan {i}", s) for i, s in enumerate(scans)]


def _same_scan(a: LaserScan, b: LaserScan) -> bool:
    return (np.array_equal(a.ranges, b.ranges, equal_nan=True)
            and (a.angle_min, a.angle_increment, a.range_min, a.range_max, a.stamp,
                 a.time_increment) == (b.angle_min, b.angle_increment, b.range_min,
                                       b.range_max, b.stamp, b.time_increment))


def _copy_scan(scan: LaserScan) -> LaserScan:
    return scan.with_ranges(scan.ranges.copy())


def _check_spd(component, covs, what: str):
    covs = np.asarray(covs, float)
    _check(component, np.all(np.isfinite(covs)), f"{what}: covariance not finite")
    if covs.size == 0:
        return
    asym = np.abs(covs - np.swapaxes(covs, -1, -2)).max()
    scale = max(np.abs(covs).max(), 1e-300)
    _check(component, asym <= 1e-9 * scale, f"{what}: covariance not symmetric (|C - C^T| = {asym:.3g})")
    eig = np.linalg.eigvalsh(0.5 * (covs + np.swapaxes(covs, -1, -2)))
    _check(component, np.all(eig > 0), f"{what}: covariance not positive definite "
                                       f"(smallest eigenvalue {eig.min():.3g})")


def _check_angle(component, angle, what: str):
    angle = np.asarray(angle, float)
    _check(component, np.all(np.isfinite(angle)), f"{what}: not finite")
    _check(component, np.all((angle >= -math.pi) & (angle < math.pi)),
           f"{what}: angle outside [-pi, pi) (got {angle[(angle < -math.pi) | (angle >= math.pi)][:3]})")


# -------------------------------------------------------------- extractors
def _check_observed(component, lines, scan: LaserScan, name: str):
    _check(component, isinstance(lines, ObservedLines),
           f"{name}: extract() returned {type(lines).__name__}, not ObservedLines")
    k, n_valid = len(lines), int(np.count_nonzero(scan.valid()))
    if k == 0:
        return
    _check(component, np.all(np.isfinite(lines.rho)) and np.all(lines.rho >= 0),
           f"{name}: rho must be finite and >= 0 (metres)")
    _check_angle(component, lines.alpha, f"{name}: alpha")
    _check_spd(component, lines.covariance, f"{name}: (rho, alpha)")
    _check(component, np.all(lines.n_points >= 2), f"{name}: a line with fewer than 2 points")
    _check(component, lines.n_points.sum() <= n_valid + k,
           f"{name}: lines use {lines.n_points.sum()} points but the scan has {n_valid} valid beams")
    for end in ("start", "end"):
        pts = getattr(lines, end)
        _check(component, np.all(np.isfinite(pts)), f"{name}: {end} not finite")
        off = np.abs(pts[:, 0] * np.cos(lines.alpha) + pts[:, 1] * np.sin(lines.alpha) - lines.rho)
        _check(component, np.all(off <= 1e-6 + 1e-9 * lines.rho),
               f"{name}: {end} points are not on their lines (off by {off.max():.3g} m)")


def _same_lines(a: ObservedLines, b: ObservedLines) -> bool:
    return len(a) == len(b) and all(np.array_equal(getattr(a, f), getattr(b, f))
                                    for f in ("rho", "alpha", "covariance", "n_points", "start", "end"))


def check_line_extractor(component, scans=None, *, expect_wall: bool = True) -> dict:
    """Check a :class:`~lfcs.components.LineExtractor`.

    Parameters
    ----------
    component
        An object with ``extract(scan) -> ObservedLines``.
    scans : dict or list of LaserScan, optional
        Scans to use (default :func:`synthetic_scans`).
    expect_wall : bool
        With the default scans, also require that the noise-free
        ``single-wall`` scan yields its wall (rho 2 m, alpha 0) within 5 cm
        and 0.05 rad.

    Returns
    -------
    dict
        Scan name -> number of lines extracted.
    """
    counts = {}
    for name, scan in _scan_list(scans):
        before = _copy_scan(scan)
        lines = component.extract(scan)
        _check(component, _same_scan(scan, before), f"{name}: extract() modified its input scan")
        _check_observed(component, lines, scan, name)
        again = component.extract(scan)
        _check(component, _same_lines(lines, again),
               f"{name}: two calls gave different lines (not deterministic; seed per call)")
        counts[name] = len(lines)
    if scans is None and expect_wall:
        lines = component.extract(synthetic_scans()["single-wall"])
        hit = (np.abs(lines.rho - 2.0) < 0.05) & (np.abs(angle_diff(lines.alpha, 0.0)) < 0.05)
        _check(component, np.any(hit), "single-wall: the wall at rho = 2 m, alpha = 0 was not found")
    if scans is None:
        _check(component, counts["no-returns"] == 0, "no-returns: lines from a scan without returns")
    return counts


# ----------------------------------------------------------------- filters
def check_scan_filter(component, scans=None, motion=(0.5, 0.4)) -> dict:
    """Check a :class:`~lfcs.components.ScanFilter`.

    ``apply(scan)`` and ``apply(scan, motion)`` must return a
    :class:`LaserScan` with the input's beam geometry, every beam either NaN
    (rejected) or a positive finite range, without modifying the input, and
    the same result when called twice.

    Returns
    -------
    dict
        Scan name -> beams rejected (NaN in the output) without motion.
    """
    rejected = {}
    for name, scan in _scan_list(scans):
        before = _copy_scan(scan)
        for m in (None, motion):
            out = component.apply(scan, m) if m is not None else component.apply(scan)
            label = f"{name} (motion {m})"
            _check(component, _same_scan(scan, before), f"{label}: apply() modified its input scan")
            _check(component, isinstance(out, LaserScan),
                   f"{label}: apply() returned {type(out).__name__}, not LaserScan")
            _check(component, len(out) == len(scan) and out.angle_min == scan.angle_min
                   and out.angle_increment == scan.angle_increment,
                   f"{label}: beam geometry changed ({len(scan)} -> {len(out)} beams)")
            r = out.ranges
            _check(component, np.all(np.isnan(r) | (np.isfinite(r) & (r > 0))),
                   f"{label}: rejected beams must be NaN (found 0, inf or negative ranges)")
            again = component.apply(scan, m) if m is not None else component.apply(scan)
            _check(component, _same_scan(out, again), f"{label}: two calls differ (not deterministic)")
            if m is None:
                rejected[name] = int(np.count_nonzero(np.isnan(r)))
    return rejected


# ------------------------------------------------------------- log readers
def _fingerprint(path: Path) -> str:
    digest = hashlib.sha256()
    files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    for f in files:
        digest.update(str(f).encode())
        digest.update(f.read_bytes())
    return digest.hexdigest()


def _event_key(event):
    if isinstance(event, OdometryEvent):
        return ("odom", event.t, tuple(event.pose))
    return ("scan", event.t, event.scan.ranges.tobytes(), event.scan.angle_min)


def _check_event(component, event, previous_t: float, index: int) -> float:
    where = f"event {index}"
    _check(component, isinstance(event, (OdometryEvent, ScanEvent)),
           f"{where}: {type(event).__name__} is not an OdometryEvent or ScanEvent")
    _check(component, math.isfinite(event.t), f"{where}: time not finite")
    _check(component, event.t >= previous_t, f"{where}: time {event.t} goes backwards ({previous_t})")
    if isinstance(event, OdometryEvent):
        pose = np.asarray(event.pose, float)
        _check(component, pose.shape == (3,) and np.all(np.isfinite(pose)), f"{where}: pose not 3 finite values")
        _check_angle(component, pose[2:], f"{where}: odometry theta")
    else:
        _check(component, isinstance(event.scan, LaserScan), f"{where}: scan is not a LaserScan")
    return event.t


def check_log_reader(reader, path, *, compare_first: int = 200) -> dict:
    """Check a :class:`~lfcs.components.LogReader` on a log file ``path``.

    ``read(path)`` must return an iterator (streaming, not a list) of
    time-ordered events with finite values and odometry angles in
    ``[-pi, pi)``, leave the file unchanged, yield the same first
    ``compare_first`` events when read again, and raise
    :class:`~lfcs.errors.InputError` for a missing file.

    Returns
    -------
    dict
        ``{"scans": n, "odometry": m}``.
    """
    path = Path(path)
    before = _fingerprint(path)
    stream = reader.read(path)
    _check(reader, iter(stream) is stream, "read() must return an iterator (stream), not a collection")
    counts, last, first = {"scans": 0, "odometry": 0}, -math.inf, []
    for i, event in enumerate(stream):
        last = _check_event(reader, event, last, i)
        counts["scans" if isinstance(event, ScanEvent) else "odometry"] += 1
        if i < compare_first:
            first.append(_event_key(event))
    _check(reader, counts["scans"] + counts["odometry"] > 0, f"{path}: no events read")
    _check(reader, _fingerprint(path) == before, f"{path}: read() modified the log")
    again = reader.read(path)
    second = [_event_key(e) for _, e in zip(range(compare_first), again)]
    getattr(again, "close", lambda: None)()
    _check(reader, second == first, "two reads gave different events (not deterministic)")
    missing = path.parent / f"{path.name}.does-not-exist"
    try:
        list(reader.read(missing))
    except InputError:
        pass
    else:
        _fail(reader, "reading a missing file did not raise InputError")
    return counts


# ---------------------------------------------------------------- matchers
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
    pose_cov = np.diag([0.05**2, 0.05**2, 0.02**2]) if pose_cov is None else np.asarray(pose_cov, float)
    obs, truth = _perfect_observations(linemap, pose)
    pose_before, cov_before = pose.copy(), pose_cov.copy()
    prepared = component.prepare(linemap)
    result = component.match(prepared, obs, pose, pose_cov)
    _check(component, np.array_equal(pose, pose_before) and np.array_equal(pose_cov, cov_before),
           "match() modified pose or pose_cov")
    _check(component, isinstance(result, tuple) and len(result) == 2, "match() must return (obs_index, map_index)")
    oi, mi = (np.asarray(a) for a in result)
    _check(component, oi.ndim == 1 and mi.shape == oi.shape, f"index arrays of shapes {oi.shape}, {mi.shape}")
    _check(component, oi.size == 0 or (np.issubdtype(oi.dtype, np.integer) and np.issubdtype(mi.dtype, np.integer)),
           "indices must be integer arrays")
    _check(component, np.all((oi >= 0) & (oi < len(obs))) and np.all((mi >= 0) & (mi < len(linemap))),
           "index out of range")
    _check(component, np.unique(oi).size == oi.size, "an observation matched more than once")
    again = component.match(prepared, obs, pose, pose_cov)
    _check(component, all(np.array_equal(a, b) for a, b in zip(result, again)), "two calls differ (not deterministic)")
    if expect_correct:
        walls = np.flatnonzero(linemap.lengths[truth] > 2.0)
        got = dict(zip(oi.tolist(), mi.tolist()))
        wrong = [int(truth[k]) for k in walls if got.get(int(k)) != int(truth[k])]
        _check(component, not wrong, f"perfect observations of map lines {wrong} were not matched to them")
    return {"observed": len(obs), "matched": int(oi.size)}


# ----------------------------------------------------------- motion models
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
        _check(component, all(np.array_equal(a, b) for a, b in zip(inputs, (pose, cov, odom_from, odom_to))),
               f"case {i}: predict() modified its inputs")
        new_pose, new_cov = np.asarray(new_pose, float), np.asarray(new_cov, float)
        _check(component, new_pose.shape == (3,) and new_cov.shape == (3, 3),
               f"case {i}: shapes {new_pose.shape}, {new_cov.shape} (want (3,), (3, 3))")
        _check_angle(component, new_pose[2:], f"case {i}: theta")
        _check_spd(component, new_cov, f"case {i}: pose")
        again = component.predict(pose, cov, odom_from, odom_to)
        _check(component, np.array_equal(again[0], new_pose) and np.array_equal(again[1], new_cov),
               f"case {i}: two calls differ (not deterministic)")
    start = np.array([1.0, 2.0, 3.1])
    moved, _ = component.predict(start, cov, start, np.array([1.5, 2.2, -3.0]))
    err = np.abs(np.r_[np.asarray(moved[:2]) - [1.5, 2.2], angle_diff(moved[2], -3.0)]).max()
    _check(component, err < 1e-9, f"starting at odom_from did not arrive at odom_to (error {err:.3g})")
    still, still_cov = component.predict(start, cov, np.array([4.0, -1.0, 0.2]), np.array([4.0, -1.0, 0.2]))
    _check(component, np.allclose(still, start, atol=1e-12, rtol=0), "zero motion moved the pose")
    grow = np.linalg.eigvalsh(np.asarray(still_cov) - cov).min()
    _check(component, grow >= -1e-12, f"zero motion shrank the covariance (eigenvalue {grow:.3g})")
    return {"cases": len(cases) + 2}


# ------------------------------------------------------------------- gates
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
    _check(component, isinstance(ok, (bool, np.bool_)), f"accept() returned {type(ok).__name__}, not bool")
    _check(component, bool(ok), "a zero innovation was rejected")
    nu, S_before = direction * 1000.0, S.copy()
    nu_before = nu.copy()
    _check(component, not bool(component.accept(nu, S)), "an innovation of 1000 sigma was accepted")
    _check(component, np.array_equal(nu, nu_before) and np.array_equal(S, S_before), "accept() modified its inputs")
    scales = np.geomspace(0.01, 1000.0, 40)
    answers = [bool(component.accept(direction * k, S)) for k in scales]
    _check(component, answers == sorted(answers, reverse=True), "acceptance is not monotone in |nu|")
    _check(component, answers == [bool(component.accept(direction * k, S)) for k in scales],
           "two calls differ (not deterministic)")
    one_sigma = direction / math.sqrt(direction @ np.linalg.solve(S, direction))
    return {"accepted_at_1_sigma": bool(component.accept(one_sigma, S))}


# ------------------------------------------------------------ plan readers
def _check_plan(component, plan, where: str):
    _check(component, isinstance(plan, Plan), f"{where}: read() returned {type(plan).__name__}, not Plan")
    seg = np.asarray(plan.segments)
    n = seg.shape[0]
    _check(component, seg.shape == (n, 2, 2) and np.all(np.isfinite(seg)),
           f"{where}: segments must be a finite (N, 2, 2) array in metres")
    for name, shape in (("layer", (n,)), ("handle", (n,)), ("z", (n, 2)), ("transparent", (n,)),
                        ("faces", (n,)), ("sigma", (n,))):
        _check(component, np.asarray(getattr(plan, name)).shape == shape,
               f"{where}: {name} has shape {np.asarray(getattr(plan, name)).shape}, not {shape}")
    _check(component, np.all(np.isin(plan.faces, FACES)), f"{where}: faces outside {FACES}")
    z = np.asarray(plan.z, float)
    _check(component, np.all(z[:, 0] <= z[:, 1]), f"{where}: z intervals with z_min > z_max")


def check_plan_reader(reader, path, options: PlanReadOptions | None = None) -> dict:
    """Check a :class:`~lfcs.components.PlanReader` on a plan file ``path``.

    Returns
    -------
    dict
        ``{"segments": N}``.
    """
    path = Path(path)
    options = options or PlanReadOptions()
    before = _fingerprint(path)
    plan = reader.read(path, options)
    _check_plan(reader, plan, str(path))
    _check(reader, _fingerprint(path) == before, f"{path}: read() modified the plan file")
    again = reader.read(path, options)
    _check(reader, np.array_equal(plan.segments, again.segments), "two reads differ (not deterministic)")
    try:
        reader.read(path.parent / f"{path.name}.does-not-exist", options)
    except InputError:
        pass
    else:
        _fail(reader, "reading a missing file did not raise InputError")
    return {"segments": len(plan)}
