"""A small, pure simulator for tests with known truth.

* :func:`raycast` -- a :class:`~lfcs.scans.scan.LaserScan` seen from a pose against
  a :class:`~lfcs.linemap.LineMap` (every non-transparent face is opaque from
  both sides; ``height`` keeps only the faces existing at that height), with
  the paper's polar noise.
* :func:`room_map`, :func:`corridor_map` -- small maps (free space inside,
  normals pointing into the room).
* :func:`waypoint_trajectory` -- a drive along waypoints (turn on the spot,
  then drive straight), as true poses.
* :func:`drifting_odometry` -- odometry of a true trajectory with random noise
  and systematic drift (scale error and heading drift per metre).
* :func:`simulate_log` -- the log events (odometry + scans) of a run.

Every random draw comes from the ``rng`` (a ``numpy.random.Generator``) passed in.
"""

from __future__ import annotations

import math

import numpy as np

from lfcs.geometry import angle_diff, segment_distances, segment_normals, wrap_angle
from lfcs.linemap import LineMap
from lfcs.localization.motion.diffdrive import apply_motion, relative_motion
from lfcs.noise import PAPER_NOISE, PolarNoise
from lfcs.scans.scan import LaserScan, OdometryEvent, ScanEvent

__all__ = ["raycast", "polygon_faces", "room_map", "corridor_map", "waypoint_trajectory",
           "drifting_odometry", "simulate_log"]


def raycast(linemap: LineMap, pose, *, n_beams: int = 181, angle_min: float = -math.pi / 2,
            angle_increment: float = math.pi / 180, range_max: float = 30.0,
            range_min: float = 0.0, noise: PolarNoise | None = PAPER_NOISE, rng=None,
            height: float | None = None, stamp: float = 0.0) -> LaserScan:
    """Simulate one laser scan.

    Parameters
    ----------
    linemap : LineMap
    pose : array_like, shape (3,)
        Sensor pose in the map, metres and radians.
    n_beams, angle_min, angle_increment
        Beam geometry (radians).
    range_max, range_min : float
        Metres; beyond ``range_max`` (or no hit) the range is ``inf``.
    noise : PolarNoise or None
        Range and bearing noise; ``None`` for exact ranges.
    rng : numpy.random.Generator, optional
        Required when ``noise`` is given (default ``default_rng(0)``).
    height : float, optional
        Scanning-plane height, metres (``linemap.at_height``).
    stamp : float
        Scan time, seconds.

    Returns
    -------
    LaserScan
    """
    lm = linemap if height is None else linemap.at_height(height)
    lm = lm.select(~lm.transparent)
    x, y, th = (float(v) for v in pose)
    bearings = angle_min + angle_increment * np.arange(n_beams)
    cast = bearings.copy()
    if noise is not None:
        rng = np.random.default_rng(0) if rng is None else rng
        cast = cast + rng.normal(0.0, noise.sigma_bearing, n_beams)
    directions = np.stack([np.cos(th + cast), np.sin(th + cast)], -1)
    ranges = segment_distances(np.array([x, y], float), directions, lm.start, lm.end)
    if noise is not None:
        ranges = ranges + rng.normal(0.0, noise.sigma_range, n_beams)
    ranges = np.where((ranges > range_max) | (ranges < range_min), np.inf, ranges)
    return LaserScan(ranges, angle_min, angle_increment, range_min, range_max, stamp)


def polygon_faces(vertices, *, inward: bool = True):
    """Faces ``(start, end, normal)`` of a closed polygon given counter-clockwise.

    ``inward=True`` puts free space inside (a room); ``False`` outside (a pillar).
    """
    v = np.asarray(vertices, float)
    start, end = v, np.roll(v, -1, axis=0)
    left = segment_normals(start, end, on_degenerate="nan")
    return start, end, left if inward else -left


def room_map(width: float = 10.0, depth: float = 8.0, *, pillars=((6.5, 5.0, 0.6),),
             sigma_rho: float = 0.0, sigma_alpha: float = 0.0) -> LineMap:
    """A rectangular room ``[0, width] x [0, depth]`` with square pillars.

    Parameters
    ----------
    width, depth : float
        Room size, metres.
    pillars : iterable of (cx, cy, side)
        Square pillars (metres) that break the room's symmetry.
    sigma_rho, sigma_alpha : float
        Standard deviations given to every face's ``(rho, alpha)`` (metres, radians).
    """
    parts = [polygon_faces([(0, 0), (width, 0), (width, depth), (0, depth)])]
    for cx, cy, side in pillars:
        h = side / 2
        parts.append(polygon_faces([(cx - h, cy - h), (cx + h, cy - h), (cx + h, cy + h),
                                    (cx - h, cy + h)], inward=False))
    return _faces_map(parts, sigma_rho, sigma_alpha, "room")


def corridor_map(length: float = 30.0, width: float = 2.0, *, sigma_rho: float = 0.0,
                 sigma_alpha: float = 0.0) -> LineMap:
    """A straight closed corridor ``[0, length] x [0, width]`` (metres).

    Away from its end walls only the two long walls are seen: the position
    along the corridor is then unobservable (a test case for audits).
    """
    parts = [polygon_faces([(0, 0), (length, 0), (length, width), (0, width)])]
    return _faces_map(parts, sigma_rho, sigma_alpha, "corridor")


def _faces_map(parts, sigma_rho, sigma_alpha, name) -> LineMap:
    start = np.concatenate([p[0] for p in parts])
    end = np.concatenate([p[1] for p in parts])
    normal = np.concatenate([p[2] for p in parts])
    cov = np.tile(np.diag([sigma_rho**2, sigma_alpha**2]), (start.shape[0], 1, 1))
    return LineMap.from_faces(start, end, normal, covariance=cov, meta={"source": f"simulated {name}"})


def waypoint_trajectory(waypoints, *, step: float = 0.05, turn_step: float = 0.05,
                        start_heading: float | None = None) -> np.ndarray:
    """True poses driving through ``waypoints``: turn on the spot, then go straight.

    Parameters
    ----------
    waypoints : array_like, shape (W, 2)
        Metres.
    step : float
        Translation per pose, metres.
    turn_step : float
        Rotation per pose while turning, radians.
    start_heading : float, optional
        Initial heading (default towards the second waypoint).

    Returns
    -------
    ndarray, shape (T, 3)
    """
    wp = np.asarray(waypoints, float)
    heading = (math.atan2(*(wp[1] - wp[0])[::-1]) if start_heading is None else start_heading)
    poses = [(wp[0, 0], wp[0, 1], wrap_angle(heading))]
    for a, b in zip(wp[:-1], wp[1:]):
        target = math.atan2(b[1] - a[1], b[0] - a[0])
        turn = angle_diff(target, heading)
        for f in np.linspace(0, 1, max(int(abs(turn) / turn_step), 1) + 1)[1:]:
            poses.append((a[0], a[1], wrap_angle(heading + f * turn)))
        heading = target
        dist = math.hypot(*(b - a))
        for f in np.linspace(0, 1, max(int(dist / step), 1) + 1)[1:]:
            poses.append((a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), heading))
    return np.array(poses)


def drifting_odometry(true_poses, *, rng, noise=(0.02, 0.002, 0.01, 0.0005),
                      scale_error: float = 0.03, heading_drift: float = 0.02,
                      start=None) -> np.ndarray:
    """Odometry that integrates noisy, biased increments of a true trajectory.

    Parameters
    ----------
    true_poses : array_like, shape (T, 3)
    rng : numpy.random.Generator
    noise : (a1, a2, a3, a4)
        Random noise coefficients as in :mod:`lfcs.localization.motion.diffdrive` (variances).
    scale_error : float
        Relative error of every translation (systematic).
    heading_drift : float
        Systematic heading error per metre driven, radians/metre.
    start : array_like, shape (3,), optional
        First odometry pose (default the first true pose).

    Returns
    -------
    ndarray, shape (T, 3)
        Odometry poses (odom frame).
    """
    poses = np.asarray(true_poses, float)
    a1, a2, a3, a4 = noise
    out = [np.asarray(poses[0] if start is None else start, float)]
    for p, q in zip(poses[:-1], poses[1:]):
        rot1, trans, rot2 = relative_motion(p, q)
        t2 = trans * trans
        r1 = rot1 + rng.normal(0, math.sqrt(a1 * rot1 * rot1 + a2 * t2))
        tr = trans * (1 + scale_error) + rng.normal(0, math.sqrt(a3 * t2 + a4 * (rot1**2 + rot2**2)))
        r2 = rot2 + heading_drift * abs(trans) + rng.normal(0, math.sqrt(a1 * rot2 * rot2 + a2 * t2))
        out.append(apply_motion(out[-1], (r1, tr, r2)))
    return np.array(out)


def simulate_log(linemap: LineMap, true_poses, odom_poses, *, dt: float = 0.1,
                 scan_every: int = 2, rng, offset=(0.0, 0.0, 0.0), **scan_kwargs):
    """Log events of a simulated run, in time order.

    Parameters
    ----------
    linemap : LineMap
    true_poses, odom_poses : array_like, shape (T, 3)
        Robot poses (truth, map frame) and odometry (odom frame).
    dt : float
        Time between poses, seconds.
    scan_every : int
        A scan every ``scan_every`` poses (odometry at every pose).
    rng : numpy.random.Generator
    offset : array_like, shape (3,)
        Sensor pose on the robot.
    **scan_kwargs
        Passed to :func:`raycast`.

    Returns
    -------
    events : list of OdometryEvent and ScanEvent
    scan_truth : ndarray, shape (S, 3)
        True robot pose at each scan.
    """
    from lfcs.localization.ekf import sensor_pose

    events, truth = [], []
    for i, (p, o) in enumerate(zip(np.asarray(true_poses), np.asarray(odom_poses))):
        t = i * dt
        events.append(OdometryEvent(t, tuple(float(v) for v in o)))
        if i % scan_every == 0:
            pose, _ = sensor_pose(p, offset)
            scan = raycast(linemap, pose, rng=rng, stamp=t, **scan_kwargs)
            events.append(ScanEvent(t, scan, tuple(float(v) for v in o)))
            truth.append(p)
    return events, np.array(truth)
