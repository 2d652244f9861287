"""Conformance checks of log readers and plan readers (file-based components)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from lfcs.errors import InputError
from lfcs.mapping.plan import FACES, Plan, PlanReadOptions
from lfcs.scans.scan import LaserScan, OdometryEvent, ScanEvent
from lfcs.testing._base import check_angle, fail, fingerprint, require

__all__ = ["check_log_reader", "check_plan_reader"]


def _event_key(event):
    if isinstance(event, OdometryEvent):
        return ("odom", event.t, tuple(event.pose))
    return ("scan", event.t, event.scan.ranges.tobytes(), event.scan.angle_min)


def _check_event(component, event, previous_t: float, index: int) -> float:
    where = f"event {index}"
    require(component, isinstance(event, (OdometryEvent, ScanEvent)),
           f"{where}: {type(event).__name__} is not an OdometryEvent or ScanEvent")
    require(component, math.isfinite(event.t), f"{where}: time not finite")
    require(component, event.t >= previous_t,
           f"{where}: time {event.t} goes backwards ({previous_t})")
    if isinstance(event, OdometryEvent):
        pose = np.asarray(event.pose, float)
        require(component, pose.shape == (3,) and np.all(np.isfinite(pose)),
               f"{where}: pose not 3 finite values")
        check_angle(component, pose[2:], f"{where}: odometry theta")
    else:
        require(component, isinstance(event.scan, LaserScan), f"{where}: scan is not a LaserScan")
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
    before = fingerprint(path)
    stream = reader.read(path)
    require(reader, iter(stream) is stream,
           "read() must return an iterator (stream), not a collection")
    counts, last, first = {"scans": 0, "odometry": 0}, -math.inf, []
    for i, event in enumerate(stream):
        last = _check_event(reader, event, last, i)
        counts["scans" if isinstance(event, ScanEvent) else "odometry"] += 1
        if i < compare_first:
            first.append(_event_key(event))
    require(reader, counts["scans"] + counts["odometry"] > 0, f"{path}: no events read")
    require(reader, fingerprint(path) == before, f"{path}: read() modified the log")
    again = reader.read(path)
    second = [_event_key(e) for _, e in zip(range(compare_first), again)]
    getattr(again, "close", lambda: None)()
    require(reader, second == first, "two reads gave different events (not deterministic)")
    missing = path.parent / f"{path.name}.does-not-exist"
    try:
        list(reader.read(missing))
    except InputError:
        pass
    else:
        fail(reader, "reading a missing file did not raise InputError")
    return counts


def _check_plan(component, plan, where: str):
    require(component, isinstance(plan, Plan),
           f"{where}: read() returned {type(plan).__name__}, not Plan")
    seg = np.asarray(plan.segments)
    n = seg.shape[0]
    require(component, seg.shape == (n, 2, 2) and np.all(np.isfinite(seg)),
           f"{where}: segments must be a finite (N, 2, 2) array in metres")
    for name, shape in (("layer", (n,)), ("handle", (n,)), ("z", (n, 2)), ("transparent", (n,)),
                        ("faces", (n,)), ("sigma", (n,))):
        require(component, np.asarray(getattr(plan, name)).shape == shape,
               f"{where}: {name} has shape {np.asarray(getattr(plan, name)).shape}, not {shape}")
    require(component, np.all(np.isin(plan.faces, FACES)), f"{where}: faces outside {FACES}")
    z = np.asarray(plan.z, float)
    require(component, np.all(z[:, 0] <= z[:, 1]), f"{where}: z intervals with z_min > z_max")


def check_plan_reader(reader, path, options: PlanReadOptions | None = None) -> dict:
    """Check a :class:`~lfcs.components.PlanReader` on a plan file ``path``.

    Returns
    -------
    dict
        ``{"segments": N}``.
    """
    path = Path(path)
    options = options or PlanReadOptions()
    before = fingerprint(path)
    plan = reader.read(path, options)
    _check_plan(reader, plan, str(path))
    require(reader, fingerprint(path) == before, f"{path}: read() modified the plan file")
    again = reader.read(path, options)
    require(reader, np.array_equal(plan.segments, again.segments),
           "two reads differ (not deterministic)")
    try:
        reader.read(path.parent / f"{path.name}.does-not-exist", options)
    except InputError:
        pass
    else:
        fail(reader, "reading a missing file did not raise InputError")
    return {"segments": len(plan)}
