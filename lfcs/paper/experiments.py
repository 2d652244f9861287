"""The paper's §6 experiments on generated worlds: one task per (room, mode, seed).

Every task is a pure function of its arguments (its ``seed`` makes its random
streams), so the results do not depend on the executor that runs them.  The
EKF is reached through the ``localize`` callable the caller passes
(``localize(linemap, events, initial_pose=..., initial_cov=...)`` -> estimates,
e.g. :func:`lfcs.localize`), which keeps this module free of the plugin layer.

* :func:`table4_task` -- a moving robot with drifting odometry in a Fig. 7 room,
  laser at 2.0 m (LFCS, map = the walls) or 0.5 m (not LFCS, map = walls + the
  inner contour): mean |error| in x, y, theta and features per scan;
* :func:`fig8_task` -- a still robot in the 40 x 40 m room starting with a pose
  error: the error over time;
* :func:`table1_task` -- scans at 0.1, 0.9 and 2.0 m from the same pose and time
  in a cluttered room with people or a corridor with people: the unevenness
  ratios ``Upsilon = U_i / U_j`` and, given the EKF, the lines per scan at the top
  and bottom views of the same scans (:func:`still_features`).

Metres, radians, seconds.
"""

from __future__ import annotations

import numpy as np

from lfcs.localization.evaluation import pose_errors
from lfcs.scans.scan import OdometryEvent, ScanEvent
from lfcs.scans.unevenness import laser_scan_profile, polyline_chord
from lfcs.simulation.people import Crowd
from lfcs.simulation.robot import LaserSpec, OdometrySpec, laser_scan, route_poses, simulate_run
from lfcs.simulation.paper_rooms import paper_corridor, paper_room
from lfcs.simulation.world import make_world

__all__ = ["LFCS_HEIGHT", "LOW_HEIGHT", "VIEW_HEIGHTS", "streams", "table4_task", "fig8_task",
           "table1_task", "FEATURE_VIEWS", "still_features", "pose_errors", "LEG_LASER",
           "people_scans_task"]

#: Laser heights of the two cases ("LFCS" and "not LFCS"), metres.
LFCS_HEIGHT, LOW_HEIGHT = 2.0, 0.5
#: The bottom, mid and top views of §6.1, metres.
VIEW_HEIGHTS = (0.1, 0.9, 2.0)


def streams(seed: int, count: int):
    """``count`` independent generators of task ``seed``."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(count)]


def _run(world, height, poses, rng, localize, *, seconds_odom=OdometrySpec(), **kw):
    linemap = world.linemap
    laser = LaserSpec(height=height)
    events, truth = [], {}
    for event, row in simulate_run(world, None, poses, laser=laser, odometry=seconds_odom,
                                   rng=rng):
        events.append(event)
        if row is not None:
            truth[row[0]] = row[1:]
    est = list(localize(linemap.at_height(height), events, **kw))
    feats = np.array([(e.n_extracted, e.n_matched) for e in est]).reshape(-1, 2)
    return pose_errors(est, truth), feats, sum(bool(e.lost) for e in est)


def table4_task(size: float, lfcs: bool, seed: int, seconds: float, localize) -> dict:
    """One Table 4 run: mean |error| x, y (m), theta (rad), features per scan, lost scans.

    The room (its inner contour) and the route depend on ``seed`` only, so the
    LFCS and not-LFCS runs of a seed share them.
    """
    room_rng, route_rng, sim_rng = streams(seed, 3)
    linemap = paper_room(size, room_rng)
    world = make_world(linemap)
    poses = route_poses(world, "random", seconds, 1.0 / OdometrySpec().rate, route_rng,
                        margin=1.5)
    err, feats, lost = _run(world, LFCS_HEIGHT if lfcs else LOW_HEIGHT, poses, sim_rng, localize)
    return {"size": size, "lfcs": lfcs, "seed": seed, "x": float(err[:, 0].mean()),
            "y": float(err[:, 1].mean()), "theta": float(err[:, 2].mean()),
            "extracted": float(feats[:, 0].mean()), "matched": float(feats[:, 1].mean()),
            "lost": lost, "scans": int(err.shape[0])}


def fig8_task(lfcs: bool, seed: int, seconds: float, localize, *, size: float = 40.0,
              offset=(0.3, -0.3, 0.05)) -> dict:
    """A still robot whose filter starts ``offset`` (m, m, rad) off: error over time."""
    room_rng, route_rng, sim_rng = streams(seed, 3)
    linemap = paper_room(size, room_rng)
    world = make_world(linemap)
    poses = route_poses(world, "still", seconds, 1.0 / OdometrySpec().rate, route_rng, margin=3.0)
    start = poses[0] + np.asarray(offset)
    cov = np.diag([offset[0] ** 2, offset[1] ** 2, offset[2] ** 2]) * 4.0
    err, feats, lost = _run(world, LFCS_HEIGHT if lfcs else LOW_HEIGHT, poses, sim_rng,
                            localize, initial_pose=start, initial_cov=cov)
    return {"lfcs": lfcs, "seed": seed, "errors": err.tolist(),
            "matched": float(feats[:, 1].mean()), "lost": lost}


def _view_u(scans) -> np.ndarray:
    out = []
    for scan in scans:
        with np.errstate(invalid="ignore"):   # inf * sin(0) of no-return beams: masked below
            points, valid = laser_scan_profile(scan)
        P, C, _ = polyline_chord(points, valid)
        out.append(P / C if C > 1e-3 else np.nan)
    return np.array(out)


def table1_task(kind: str, seed: int, scans: int = 20, *, people_per_100m2: float = 5.0,
                clutter_per_100m2: float = 8.0, fixtures=None, localize=None) -> dict:
    """Upsilon ratios of ``scans`` scan triples (0.1, 0.9, 2.0 m) at one pose over time
    (4 Hz) in a ``"room"`` (Fig. 7 room of 10 m with unmapped clutter and people) or a
    ``"corridor"`` (30 x 2.5 m, people only; ``fixtures``: keyword arguments of
    :func:`~lfcs.simulation.paper_rooms.paper_corridor`, e.g. ``{"signs": 3.0}`` per 10 m).
    ``people_per_100m2``: the crowd's density, at least one person when positive, nobody
    at 0.

    With ``localize`` (as :func:`table4_task`'s), ``features`` also holds the lines per
    scan at the top and bottom views (:data:`FEATURE_VIEWS`) of these very scans, each
    view localized from the true pose against the map at its height
    (:func:`still_features`)."""
    world_rng, crowd_rng, robot_rng = streams(seed, 3)
    if kind == "room":
        world = make_world(paper_room(10.0, world_rng), clutter=clutter_per_100m2, rng=world_rng)
    else:
        world = make_world(paper_corridor(**(fixtures or {}), rng=world_rng))
    crowd = None if people_per_100m2 <= 0 else Crowd(
        world, max(int(round(people_per_100m2 * world.free_area / 100)), 1), crowd_rng)
    pose = np.r_[world.sample_free(robot_rng, 1, margin=0.5)[0],
                 robot_rng.uniform(-np.pi, np.pi)]
    views = [[] for _ in VIEW_HEIGHTS]
    for k in range(scans):
        for _ in range(5 if crowd is not None else 0):
            crowd.step(0.05)
        for v, h in zip(views, VIEW_HEIGHTS):
            v.append(laser_scan(world, crowd, pose, LaserSpec(height=h), robot_rng, k * 0.25))
    bottom, mid, top = (_view_u(v) for v in views)
    out = {"kind": kind, "seed": seed, "people_per_100m2": people_per_100m2,
           "clutter_per_100m2": clutter_per_100m2 if kind == "room" else 0.0,
           "fixtures": dict(fixtures or {}) if kind == "corridor" else {},
           "top_bottom": (top / bottom).tolist(),
           "top_mid": (top / mid).tolist(), "mid_bottom": (mid / bottom).tolist()}
    if localize is not None:
        out["features"] = {name: still_features(world.linemap.at_height(VIEW_HEIGHTS[i]),
                                                views[i], pose, localize)
                           for name, i in FEATURE_VIEWS.items()}
    return out


#: The views whose lines per scan :func:`table1_task` counts: name -> index in
#: :data:`VIEW_HEIGHTS` (top = the LFCS, 2.0 m; bottom, 0.1 m).
FEATURE_VIEWS = {"top": 2, "bottom": 0}


def still_features(linemap, scans, pose, localize, *, sigma=(0.01, 0.01, 0.005)) -> dict:
    """Mean lines extracted and matched per scan when ``localize`` tracks a still robot at
    its true ``pose`` (metres, radians; started there with standard deviations ``sigma``)
    through ``scans`` (4 Hz) against ``linemap`` (the map at the scans' height)."""
    events = []
    for scan in scans:
        events += [OdometryEvent(scan.stamp, (0.0, 0.0, 0.0)), ScanEvent(scan.stamp, scan)]
    est = list(localize(linemap, events, initial_pose=np.asarray(pose, float),
                        initial_cov=np.diag(np.square(sigma))))
    feats = np.array([(e.n_extracted, e.n_matched) for e in est], float).reshape(-1, 2)
    return {"extracted": float(feats[:, 0].mean()), "matched": float(feats[:, 1].mean()),
            "scans": int(feats.shape[0]), "lost": sum(bool(e.lost) for e in est)}


#: The leg-tracker laser (``../shared/data/scans/leg-tracker-people``): 180 deg, 512 beams,
#: range max 5.6 m, 10 Hz; at leg height.
LEG_LASER = LaserSpec(height=0.3, fov=np.pi, beams=512, range_max=5.6, rate=10.0)


def people_scans_task(seed: int, scans: int = 300, people: int = 3, *,
                      room=(8.0, 6.0), laser: LaserSpec = LEG_LASER) -> dict:
    """``scans`` scans (metres, ``inf`` = no return) of a still ``laser`` at the middle of
    one short wall of a ``room`` (m x m, walls only) looking along it, ``people`` walking
    past (:class:`~lfcs.simulation.people.Crowd`, stepped ``1 / laser.rate`` s a scan)."""
    world_rng, crowd_rng, scan_rng = streams(seed, 3)
    world = make_world(paper_corridor(*room))
    crowd = Crowd(world, people, crowd_rng)
    pose = np.array([0.3, room[1] / 2, 0.0])
    out = []
    for k in range(scans):
        crowd.step(1.0 / laser.rate)
        out.append(laser_scan(world, crowd, pose, laser, scan_rng, k / laser.rate))
    return {"seed": seed, "ranges": np.array([s.ranges for s in out]),
            "bearings": out[0].bearings}
