"""Odometry that lies: the lying-odometry suite of a log, as pure functions on its events.

Each function takes the time-ordered events of a log (:class:`~lfcs.scans.scan.OdometryEvent`
and :class:`~lfcs.scans.scan.ScanEvent`) and returns a new list with the odometry
re-integrated from changed increments; scans, times and everything else are kept.  The
odometry of a log comes in two streams -- the messages and the poses a log attaches to its
scans (CARMEN's FLASER) -- sampled at different instants, so each stream is rewritten on its
own (increments between consecutive poses of one stream, ``u = (-) o (+) o'`` in the robot
frame of the first) by the same rule; a change tied to an instant (a jump) applies to both at
the same time.  Unchanged increments give back the same poses (to rounding).

The suite of issue 19 (:data:`LYING_SUITE`): reversals read as forward motion (a sign lost in
the driver), a 5 % scale error, a heading drift of 2 deg per metre, a 0.5 m jump every 200
scans, 10 % of the odometry readings dropped.  Random choices take a ``seed``: the same seed
gives the same events.  Units: metres, radians.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from lfcs.localization.se2 import compose_pose, invert_pose
from lfcs.scans.scan import OdometryEvent, ScanEvent

__all__ = ["rewrite_odometry", "reversals_forward", "scale_error", "heading_drift", "jumps",
           "drop_odometry", "LYING_SUITE", "lying_variant"]


def _pose_of(ev):
    if isinstance(ev, OdometryEvent):
        return ev.pose
    return ev.odom_pose if isinstance(ev, ScanEvent) else None


def _with_pose(ev, pose):
    pose = (float(pose[0]), float(pose[1]), math.remainder(float(pose[2]), 2 * math.pi))
    if isinstance(ev, OdometryEvent):
        return dataclasses.replace(ev, pose=pose)
    return dataclasses.replace(ev, odom_pose=pose)


def rewrite_odometry(events, change) -> list:
    """The events with each odometry stream re-integrated from ``change(t, u) -> u'``.

    Parameters
    ----------
    events : iterable of OdometryEvent / ScanEvent
    change : callable
        ``change(t, u, stream) -> u'``: the increment ``u = (dx, dy, dtheta)`` (tuple of
        float, robot frame of the previous pose of the stream, metres and radians) that ends
        at time ``t`` seconds, in ``stream`` (``"messages"`` or ``"scans"``), and what the
        lying odometry reports instead.

    Returns
    -------
    list
        The events in the same order; the first pose of each stream is kept.
    """
    raw_prev, new_prev, out = {}, {}, []
    for ev in events:
        pose = _pose_of(ev)
        if pose is None:
            out.append(ev)
            continue
        stream = "messages" if isinstance(ev, OdometryEvent) else "scans"
        if stream not in raw_prev:
            new = tuple(float(v) for v in pose)
        else:
            u = compose_pose(invert_pose(raw_prev[stream]), pose)
            u = (u[0], u[1], math.remainder(u[2], 2 * math.pi))
            new = compose_pose(new_prev[stream], change(float(ev.t), u, stream))
        raw_prev[stream], new_prev[stream] = pose, new
        out.append(_with_pose(ev, new))
    return out


def reversals_forward(events) -> list:
    """Every backward step (``dx < 0``) reported as the same step forward: ``(-dx, -dy)``."""
    return rewrite_odometry(events, lambda t, u, s: (-u[0], -u[1], u[2]) if u[0] < 0 else u)


def scale_error(events, scale: float = 1.05) -> list:
    """Every translation reported ``scale`` times as long (1.05: 5 % too long)."""
    return rewrite_odometry(events, lambda t, u, s: (scale * u[0], scale * u[1], u[2]))


def heading_drift(events, rad_per_m: float = math.radians(2.0)) -> list:
    """A heading error of ``rad_per_m`` radians per metre driven, added to every step."""
    return rewrite_odometry(events, lambda t, u, s: (u[0], u[1],
                                                     u[2] + rad_per_m * math.hypot(u[0], u[1])))


def jumps(events, every: int = 200, distance: float = 0.5, seed: int = 0) -> list:
    """A jump of ``distance`` metres (random direction, robot frame) every ``every`` scans.

    The odometry jumps at the time of scans ``every, 2 every, ...`` (both streams, at their
    first pose at or after that time): a bump, a wheel slip, a kidnap.
    """
    events = list(events)
    times = [ev.t for ev in events if isinstance(ev, ScanEvent)][every::every]
    angles = np.random.default_rng(seed).uniform(-math.pi, math.pi, len(times))
    jump = [(distance * math.cos(a), distance * math.sin(a), 0.0) for a in angles]
    done = {"messages": 0, "scans": 0}

    def change(t, u, stream):
        k = done[stream]
        if k < len(times) and t >= times[k]:
            done[stream] = k + 1 + int(np.searchsorted(times[k + 1:], t, side="right"))
            return compose_pose(u, jump[k])
        return u

    return rewrite_odometry(events, change)


def drop_odometry(events, fraction: float = 0.1, seed: int = 0) -> list:
    """Each odometry reading lost with probability ``fraction``.

    A lost message is removed; a lost pose attached to a scan is removed from the scan (its
    odometry is then the latest message's, as a log without attached poses gives).
    """
    events = list(events)
    lost = np.random.default_rng(seed).random(len(events)) < fraction
    out = []
    for ev, drop in zip(events, lost):
        if not drop or _pose_of(ev) is None:
            out.append(ev)
        elif isinstance(ev, ScanEvent):
            out.append(dataclasses.replace(ev, odom_pose=None))
    return out


#: The lying-odometry suite of issue 19: name -> function of ``(events, seed)``.
LYING_SUITE = {
    "reversals": lambda events, seed=0: reversals_forward(events),
    "scale": lambda events, seed=0: scale_error(events, 1.05),
    "drift": lambda events, seed=0: heading_drift(events, math.radians(2.0)),
    "jumps": lambda events, seed=0: jumps(events, 200, 0.5, seed),
    "drop": lambda events, seed=0: drop_odometry(events, 0.1, seed),
}


def lying_variant(events, name: str, seed: int = 0) -> list:
    """The events of one variant of :data:`LYING_SUITE` (``"clean"``: unchanged, as a list)."""
    if name == "clean":
        return list(events)
    if name not in LYING_SUITE:
        raise ValueError(f"unknown lying-odometry variant {name!r}; expected one of "
                         f"clean, {', '.join(LYING_SUITE)}")
    return LYING_SUITE[name](events, seed)
