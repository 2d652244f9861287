"""A long simulated run streamed in chunks: bounded memory, batched scans.

:func:`stream_tour` is the streaming counterpart of
:func:`lfcs.simulation.robot.simulate_run` on a random tour: it draws the
tour leg by leg (random free goals in line of sight), the drifting odometry
chunk by chunk (:func:`lfcs.simulation.simple.drifting_odometry`
continued from the last pose) and the scans of a chunk in one compiled call
(:func:`lfcs.simulation.scanner.scan_ranges`, the crowd stepping at every
odometry pose), and yields the same ``(event, truth)`` pairs.  Only one chunk
of poses is held at a time, so a 5-hour run takes the memory of a minute's.
Metres, radians, seconds; every draw comes from the generators passed in.
"""

from __future__ import annotations

import math

import numpy as np

from lfcs.simulation.simple import drifting_odometry, waypoint_trajectory
from lfcs.scans.scan import LaserScan, OdometryEvent, ScanEvent
from lfcs.simulation.scanner import scan_ranges

__all__ = ["tour_chunks", "stream_tour"]


def _clear_corridor(world, a, b, margin: float) -> bool:
    """The walk ``a -> b`` (longer than 0.1 m) crosses nothing and stays ``margin`` metres
    from every obstacle at points 0.1 m apart (so within 5 cm of ``margin`` in between)."""
    length = float(np.hypot(*(b - a)))
    if length < 0.1 or not world.clear_path(a, b, clearance=margin):
        return False
    f = np.linspace(0.0, 1.0, int(length / 0.1) + 2)[:, None]
    return bool((world.distance_to_obstacles(a + f * (b - a)) >= margin).all())


def tour_chunks(world, rng, dt: float, *, speed: float = 0.5, turn_rate: float = 0.8,
                margin: float = 0.6, chunk: int = 2000):
    """Endless true poses (C, 3) of a random tour, ``chunk`` at a time, every ``dt`` s:
    straight legs between random free points, each leg ``margin`` metres clear."""
    p = world.sample_free(rng, 1, margin=margin)[0]
    heading = float(rng.uniform(-math.pi, math.pi))
    buf = [np.array([[p[0], p[1], heading]])]
    size = 1
    while True:
        goal = world.sample_free(rng, 1, margin=margin)[0]
        if not _clear_corridor(world, p, goal, margin):
            continue
        leg = waypoint_trajectory(np.array([p, goal]), step=speed * dt, turn_step=turn_rate * dt,
                                  start_heading=heading)[1:]
        buf.append(leg)
        size += leg.shape[0]
        p, heading = goal, float(leg[-1, 2])
        while size >= chunk:
            allp = np.concatenate(buf)
            yield allp[:chunk]
            buf, size = [allp[chunk:]], allp.shape[0] - chunk


def stream_tour(world, crowd, *, laser, odometry, rng, seconds: float, speed: float = 0.5,
                chunk: int = 2000):
    """Yield ``(event, truth)`` of a random tour of ``seconds``: an :class:`OdometryEvent`
    at every pose (truth ``None``) and a :class:`ScanEvent` every ``odometry.rate /
    laser.rate`` poses with the true pose ``(t, x, y, theta)`` (as
    :func:`lfcs.simulation.robot.simulate_run`); the crowd (or ``None``) steps once per
    pose.  The odometry starts at the true start pose.  The same generators and
    ``chunk`` give the same events (the draws of a chunk's odometry come before its
    scans')."""
    dt = 1.0 / odometry.rate
    every = max(int(round(odometry.rate / laser.rate)), 1)
    count = int(round(seconds / dt)) + 1
    a0, inc = -laser.fov / 2, laser.fov / (laser.beams - 1)
    last_true, last_odom, i0 = None, None, 0
    for true in tour_chunks(world, rng, dt, speed=speed, chunk=chunk):
        true = true[:count - i0]
        base = true[:1] if last_true is None else last_true[None]
        odom = drifting_odometry(np.vstack([base, true]), rng=rng, noise=odometry.noise,
                                 scale_error=odometry.scale_error,
                                 heading_drift=odometry.heading_drift, start=last_odom)[1:]
        idx = np.arange(i0, i0 + true.shape[0])
        at = np.flatnonzero(idx % every == 0)
        steps = np.where(idx[at] == 0, 0, every) if crowd is not None else 0
        ranges = scan_ranges(world, crowd, true[at], laser, rng, steps, dt)
        scans = dict(zip(at.tolist(), ranges))
        for j, (p, o) in enumerate(zip(true, odom)):
            t = round(float(idx[j]) * dt, 9)
            o = tuple(float(v) for v in o)
            yield OdometryEvent(t, o), None
            if j in scans:
                scan = LaserScan(scans.pop(j), a0, inc, laser.range_min, laser.range_max, t)
                yield ScanEvent(t, scan, o), (t, float(p[0]), float(p[1]), float(p[2]))
        last_true, last_odom, i0 = true[-1], odom[-1], i0 + true.shape[0]
        if i0 >= count:
            return
