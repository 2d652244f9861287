"""A simulated robot in a crowded world: route, drifting odometry, lasers.

:func:`route_poses` turns a route (``"still"``, ``"random"`` or waypoints) into
true poses at the odometry rate; :func:`simulate_run` streams the log events
(odometry at every pose, a scan at the laser's rate) with the truth at every
scan, stepping the crowd between poses; :func:`simulate_streams` does the same
for several lasers on the same robot (the paper's Merry Porter: one above the
people's heads, one near the floor), same truth, odometry and crowd, each
laser's noise from its own generator.  The scans are simulated in chunks of
scan times, one compiled call each (:func:`lfcs.simulation.scanner.scan_ranges_multi`:
the crowd stepped once per pose, every laser scanning the same crowd), with
the bytes of :func:`laser_scan` called scan by scan.  Odometry is
:func:`lfcs.simulation.simple.drifting_odometry` (random noise plus scale
error and heading drift) starting at the true start pose.  Metres, radians,
seconds; every draw comes from the ``rng`` passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfcs.simulation.simple import drifting_odometry, waypoint_trajectory
from lfcs.noise import PAPER_NOISE, PolarNoise
from lfcs.scans.scan import LaserScan, OdometryEvent, ScanEvent
from lfcs.simulation.raycast import cast_rays
from lfcs.simulation.scanner import scan_ranges_multi

__all__ = ["LaserSpec", "OdometrySpec", "route_poses", "simulate_run", "simulate_streams",
           "laser_scan"]


@dataclass(frozen=True)
class LaserSpec:
    """A planar laser: ``height`` (m), ``fov`` (rad, centred ahead), ``beams``,
    ``range_min``/``range_max`` (m), polar ``noise`` (σ_d, σ_φ) and ``rate`` (Hz).
    Defaults: the paper's SICK at 2 m (180° with 361 beams, 26 mm, 0.125°, 4 Hz)."""

    height: float = 2.0
    fov: float = math.pi
    beams: int = 361
    range_min: float = 0.0
    range_max: float = 80.0
    noise: PolarNoise | None = PAPER_NOISE
    rate: float = 4.0


@dataclass(frozen=True)
class OdometrySpec:
    """Odometry at ``rate`` Hz: random ``noise`` (a1..a4 variances, see
    :mod:`lfcs.localization.motion.diffdrive`), ``scale_error`` (relative) and
    ``heading_drift`` (rad/m)."""

    rate: float = 20.0
    noise: tuple[float, float, float, float] = (0.02, 0.002, 0.01, 0.0005)
    scale_error: float = 0.02
    heading_drift: float = 0.01


def _random_waypoints(world, rng, length: float, margin: float):
    pts = [world.sample_free(rng, 1, margin=margin)[0]]
    total, tries = 0.0, 0
    while total < length and tries < 10000:
        tries += 1
        goal = world.sample_free(rng, 1, margin=margin)[0]
        if world.clear_path(pts[-1], goal, clearance=margin):
            total += float(np.hypot(*(goal - pts[-1])))
            pts.append(goal)
    return np.array(pts)


def route_poses(world, route, seconds: float, dt: float, rng, *, speed: float = 0.5,
                turn_rate: float = 0.8, margin: float = 0.6, start=None) -> np.ndarray:
    """True robot poses every ``dt`` seconds for ``seconds``, shape (T, 3).

    ``route``: ``"still"`` (at ``start`` or a random free pose), ``"random"``
    (a tour of random free points in line of sight, at ``speed`` m/s, turning
    at ``turn_rate`` rad/s) or waypoints ``(W, 2)``; the robot waits at the end.
    """
    count = int(round(seconds / dt)) + 1
    if isinstance(route, str) and route == "still":
        p = (np.asarray(start, float) if start is not None else
             np.r_[world.sample_free(rng, 1, margin=margin)[0], rng.uniform(-math.pi, math.pi)])
        return np.tile(p, (count, 1))
    if isinstance(route, str):
        wp = _random_waypoints(world, rng, speed * seconds * 1.2 + 1.0, margin)
    else:
        wp = np.asarray(route, float).reshape(-1, 2)
    if wp.shape[0] == 1:
        wp = np.vstack([wp, wp + 1e-3])
    poses = waypoint_trajectory(wp, step=speed * dt, turn_step=turn_rate * dt)
    if poses.shape[0] < count:
        poses = np.vstack([poses, np.tile(poses[-1], (count - poses.shape[0], 1))])
    return poses[:count]


def laser_scan(world, crowd, pose, laser: LaserSpec, rng, stamp: float) -> LaserScan:
    """One scan of ``laser`` from sensor ``pose`` (3,) against the world and the crowd."""
    starts, ends = world.at_height(laser.height)
    centers, radii = (np.zeros((0, 2)), np.zeros(0)) if crowd is None else crowd.at_height(laser.height)
    inc = laser.fov / (laser.beams - 1)
    a0 = -laser.fov / 2
    bearings = a0 + inc * np.arange(laser.beams)
    if laser.noise is not None:
        bearings = bearings + rng.normal(0.0, laser.noise.sigma_bearing, laser.beams)
    r = cast_rays(pose[:2], pose[2] + bearings, starts, ends, centers, radii)
    if laser.noise is not None:
        r = r + rng.normal(0.0, laser.noise.sigma_range, laser.beams)
    r = np.where((r > laser.range_max) | (r < laser.range_min), np.inf, r)
    return LaserScan(r, a0, inc, laser.range_min, laser.range_max, stamp)


def simulate_streams(world, crowd, true_poses, *, lasers, odometry: OdometrySpec, rngs,
                     odom_poses=None, odometry_rng=None, chunk: int = 256):
    """Stream ``(stream, event, truth)`` of a run with several lasers on one robot.

    Parameters
    ----------
    world : World
    crowd : Crowd or None
        Steps between poses (once for all lasers).
    true_poses : ndarray, shape (T, 3)
        At the odometry rate; every laser is at the robot's pose (metres, radians).
    lasers : sequence of LaserSpec
        Scanning at the same rate (``lasers[0].rate``).
    odometry : OdometrySpec
    rngs : sequence of numpy.random.Generator
        One per laser; ``rngs[0]`` also draws the odometry unless ``odometry_rng`` is
        given, so laser 0's stream is the one :func:`simulate_run` gives with
        ``rng = rngs[0]``.
    odom_poses : ndarray, shape (T, 3), optional
        Odometry readings (default: drifted from ``true_poses``).
    odometry_rng : numpy.random.Generator, optional
        Draws the odometry instead of ``rngs[0]``.
    chunk : int
        Scan times simulated per compiled call
        (:func:`lfcs.simulation.scanner.scan_ranges_multi`): the memory held is
        ``chunk`` scans per laser; the events do not depend on it.

    Yields
    ------
    tuple
        ``(None, OdometryEvent, None)`` at every pose (every stream's), then at a
        scan time ``(k, ScanEvent, (t, x, y, theta))`` for each laser ``k``.
    """
    dt = 1.0 / odometry.rate
    every = max(int(round(odometry.rate / lasers[0].rate)), 1)
    if odom_poses is None:
        odom_poses = drifting_odometry(true_poses, rng=rngs[0] if odometry_rng is None
                                       else odometry_rng, noise=odometry.noise,
                                       scale_error=odometry.scale_error,
                                       heading_drift=odometry.heading_drift)
    T = len(true_poses)
    for i0 in range(0, T, every * chunk):
        i1 = min(i0 + every * chunk, T)
        at = np.arange(i0, i1, every)
        steps = np.where(at == 0, 0, every)
        scans = scan_ranges_multi(world, crowd, true_poses[at], lasers, rngs, steps, dt)
        for i in range(i0, i1):
            t = round(i * dt, 9)
            o = tuple(float(v) for v in odom_poses[i])
            yield None, OdometryEvent(t, o), None
            if (i - i0) % every == 0:
                j, p = (i - i0) // every, true_poses[i]
                truth = (t, float(p[0]), float(p[1]), float(p[2]))
                for k, laser in enumerate(lasers):
                    scan = LaserScan(scans[k][j], -laser.fov / 2, laser.fov / (laser.beams - 1),
                                     laser.range_min, laser.range_max, t)
                    yield k, ScanEvent(t, scan, o), truth
    if crowd is not None:
        for _ in range((T - 1) % every):
            crowd.step(dt)


def simulate_run(world, crowd, true_poses, *, laser: LaserSpec, odometry: OdometrySpec, rng,
                 odom_poses=None):
    """Stream ``(event, truth)`` of a run: an :class:`OdometryEvent` at every pose (truth
    ``None``) and a :class:`ScanEvent` every ``odometry.rate / laser.rate`` poses with the
    true pose ``(t, x, y, theta)`` at its time.  The crowd (or ``None``) steps between poses."""
    for _, event, truth in simulate_streams(world, crowd, true_poses, lasers=[laser],
                                            odometry=odometry, rngs=[rng],
                                            odom_poses=odom_poses):
        yield event, truth
