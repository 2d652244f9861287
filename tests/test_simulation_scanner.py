"""Batched simulation: the same bytes as scan by scan; the streamed tour's events and memory."""

import math

import numpy as np
import pytest

from lfcs.simulation.simple import room_map
from lfcs.simulation.people import Crowd
from lfcs.simulation.robot import LaserSpec, OdometrySpec, laser_scan
from lfcs.simulation.scanner import scan_ranges, stream_scans
from lfcs.simulation.stream import stream_tour
from lfcs.simulation.world import make_world


def _world_and_crowd(seed=1, people=10):
    rng = np.random.default_rng(seed)
    world = make_world(room_map(12, 9), clutter=4, rng=rng)
    return world, Crowd(world, people, rng)


@pytest.mark.parametrize("height", [0.3, 1.0, 1.7])
def test_batch_gives_the_scan_by_scan_bytes(height):
    laser = LaserSpec(height=height)
    K = 40
    poses = np.column_stack([np.linspace(2, 10, K), np.full(K, 4.5), np.linspace(0, 6, K)])
    world, crowd = _world_and_crowd()
    rng = np.random.default_rng(9)
    ref = []
    for k, p in enumerate(poses):
        for _ in range(5 if k else 0):
            crowd.step(0.05)
        ref.append(laser_scan(world, crowd, p, laser, rng, 0.0).ranges)
    world, crowd = _world_and_crowd()
    out = scan_ranges(world, crowd, poses, laser, np.random.default_rng(9), [0] + [5] * (K - 1),
                      0.05)
    assert np.array_equal(np.array(ref), out)
    assert np.isfinite(out).mean() > 0.9
    world, crowd = _world_and_crowd()
    chunked = list(stream_scans(world, crowd, poses, np.arange(K) * 0.25, laser,
                                np.random.default_rng(9), [0] + [5] * (K - 1), 0.05, chunk=7))
    assert np.array_equal(np.array([s.ranges for s in chunked]), out)


def test_batch_without_crowd_or_noise_is_the_exact_geometry():
    world = make_world(room_map(12, 9, pillars=()))
    laser = LaserSpec(height=1.0, noise=None, beams=5, fov=math.pi)
    r = scan_ranges(world, None, [[6.0, 4.5, 0.0]], laser, None, 0, 0.05)[0]
    assert np.allclose(r, [4.5, math.hypot(4.5, 4.5), 6.0, math.hypot(4.5, 4.5), 4.5])


def test_stream_tour_events_seeded_and_bounded():
    world, crowd = _world_and_crowd(people=6)
    laser, odom = LaserSpec(height=2.0), OdometrySpec()

    def run():
        w, c = _world_and_crowd(people=6)
        return list(stream_tour(w, c, laser=laser, odometry=odom, rng=np.random.default_rng(3),
                                seconds=30.0, chunk=97))

    a, b = run(), run()
    scans = [(e, t) for e, t in a if t is not None]
    assert len(a) == 601 + 121 and len(scans) == 121                # 20 Hz odometry, 4 Hz scans
    assert all(np.array_equal(x[0].scan.ranges, y[0].scan.ranges) for x, y in
               zip(scans, [(e, t) for e, t in b if t is not None]))
    first_scan, truth = scans[0]
    assert first_scan.odom_pose == pytest.approx(truth[1:])          # odometry starts at the truth
    times = [e.t for e, _ in a]
    assert times == sorted(times) and times[-1] == pytest.approx(30.0)
    xy = np.array([t[1:3] for _, t in scans])
    assert (world.distance_to_obstacles(xy) >= 0.55).all()           # the tour keeps its margin
    assert np.ptp(xy[:, 0]) > 2.0                                    # and goes somewhere


def _scan_by_scan(world, crowd, poses, lasers, rngs, every, dt):
    """The unbatched loop ``simulate_streams`` replaced: the crowd stepped at every pose,
    every laser scanning the same crowd at a scan time."""
    out = []
    for i, p in enumerate(poses):
        if i:
            crowd.step(dt)
        if i % every == 0:
            out.append([laser_scan(world, crowd, p, laser, rng, round(i * dt, 9)).ranges
                        for laser, rng in zip(lasers, rngs)])
    return out


def test_simulate_streams_chunked_gives_the_scan_by_scan_bytes():
    from lfcs.simulation.robot import route_poses, simulate_streams

    lasers = [LaserSpec(height=0.4), LaserSpec(height=1.2, noise=None, beams=91)]
    world, crowd = _world_and_crowd(people=8)
    poses = route_poses(world, "random", 12.1, 0.05, np.random.default_rng(4))
    ref = _scan_by_scan(world, crowd, poses, lasers, [np.random.default_rng(5), None], 5, 0.05)
    ref_crowd = crowd.positions.copy()
    for chunk in (3, 256):
        world, crowd = _world_and_crowd(people=8)
        events = list(simulate_streams(world, crowd, poses, lasers=lasers,
                                       odometry=OdometrySpec(), rngs=[np.random.default_rng(5),
                                                                      None],
                                       odom_poses=poses, chunk=chunk))
        scans = [e for k, e, _ in events if k is not None]
        assert len(scans) == 2 * len(ref) == 2 * 49
        assert all(np.array_equal(s.scan.ranges, ref[j // 2][j % 2]) for j, s in
                   enumerate(scans))
        assert [e.t for k, e, _ in events if k is None] == [round(i * 0.05, 9)
                                                                for i in range(len(poses))]
        assert np.array_equal(crowd.positions, ref_crowd)     # stepped to the last pose
