"""Laser-odometry time offset: each scan's odometry pose interpolated at its own time.

:func:`odometry_at_scans` rewrites an event stream so that every
:class:`~lfcs.scans.scan.ScanEvent` carries the odometry pose interpolated (linear
in x, y and the wrapped heading) between the two odometry messages around
``t_scan + offset``; odometry events pass through unchanged and the order of
events is kept, scans being held back only until the odometry after their
time has arrived.  Before the first (after the last) message the first
(last) pose is used.  ``offset`` > 0 means the odometry clock runs ahead of
the laser's (the pose of a scan is odometry stamped ``offset`` seconds
later).
"""

from __future__ import annotations

import bisect
from collections import deque
from dataclasses import replace
from typing import Iterable, Iterator

from lfcs.geometry import angle_diff, wrap_angle
from lfcs.scans.scan import OdometryEvent, ScanEvent

__all__ = ["interpolate_pose", "pose_at", "odometry_at_scans"]


def interpolate_pose(times, poses, t: float) -> tuple:
    """Odometry pose at ``t`` (s) from sorted message ``times`` and their ``poses``."""
    i = bisect.bisect_right(times, t)
    if i == 0:
        return tuple(poses[0])
    if i == len(times):
        return tuple(poses[-1])
    t0, t1 = times[i - 1], times[i]
    p0, p1 = poses[i - 1], poses[i]
    w = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
    return (p0[0] + w * (p1[0] - p0[0]), p0[1] + w * (p1[1] - p0[1]),
            float(wrap_angle(p0[2] + w * angle_diff(p1[2], p0[2]))))


def pose_at(times, poses, t: float, tolerance: float = 0.0):
    """Pose at ``t`` (s) interpolated in sorted ``times``, ``None`` outside them (± ``tolerance``)."""
    if len(times) == 0 or t < times[0] - tolerance or t > times[-1] + tolerance:
        return None
    return interpolate_pose(times, poses, t)


def odometry_at_scans(events: Iterable, offset: float = 0.0) -> Iterator:
    """The events with every scan's odometry pose taken at ``t_scan + offset`` seconds."""
    times: list = []
    poses: list = []
    pending: deque = deque()

    def ready(ev) -> bool:
        return not isinstance(ev, ScanEvent) or (times and times[-1] >= ev.t + offset)

    def resolved(ev):
        if isinstance(ev, ScanEvent) and times:
            return replace(ev, odom_pose=interpolate_pose(times, poses, ev.t + offset))
        return ev

    for ev in events:
        if isinstance(ev, OdometryEvent) and (not times or ev.t >= times[-1]):
            times.append(float(ev.t))
            poses.append(tuple(float(v) for v in ev.pose))
        pending.append(ev)
        while pending and ready(pending[0]):
            yield resolved(pending.popleft())
    while pending:
        yield resolved(pending.popleft())
