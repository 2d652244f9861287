import math

import numpy as np
import pytest

from lfcs.geometry import lines_to_frame
from lfcs.linemap import LineMap
from lfcs.simulation.simple import (corridor_map, drifting_odometry, raycast, room_map,
                                        simulate_log, waypoint_trajectory)
from lfcs.scans.scan import OdometryEvent, ScanEvent


def test_exact_ranges_in_a_room():
    room = room_map(10.0, 8.0, pillars=())
    scan = raycast(room, (2.0, 3.0, 0.0), n_beams=3, angle_min=-math.pi / 2,
                   angle_increment=math.pi / 2, noise=None)
    np.testing.assert_allclose(scan.ranges, [3.0, 8.0, 5.0])


def test_faces_point_into_free_space():
    room = room_map()
    rho_f, _ = lines_to_frame(room.rho, room.alpha, (2.0, 2.0, 0.0))
    # the 4 room walls and the pillar's lower and left faces face the robot
    assert (rho_f[:4] > 0).all() and (rho_f[4] > 0) and (rho_f[7] > 0)
    assert rho_f[5] < 0 and rho_f[6] < 0


def test_transparent_faces_and_heights():
    wall = LineMap.from_faces([[3.0, -5.0]], [[3.0, 5.0]], [[-1.0, 0.0]],
                              z=[[0.0, 1.0]], transparent=[False])
    far = LineMap.from_faces([[6.0, -5.0]], [[6.0, 5.0]], [[-1.0, 0.0]])
    both = LineMap.concatenate([wall, far])
    kw = dict(n_beams=1, angle_min=0.0, noise=None)
    assert raycast(both, (0, 0, 0), **kw).ranges[0] == pytest.approx(3.0)
    assert raycast(both, (0, 0, 0), height=1.5, **kw).ranges[0] == pytest.approx(6.0)
    glass = LineMap.concatenate([LineMap.from_faces([[3.0, -5.0]], [[3.0, 5.0]], [[-1.0, 0.0]],
                                                    transparent=[True]), far])
    assert raycast(glass, (0, 0, 0), **kw).ranges[0] == pytest.approx(6.0)
    assert raycast(far, (0, 0, 0), range_max=5.0, **kw).ranges[0] == np.inf


def test_noise_statistics():
    room = room_map(pillars=())
    rng = np.random.default_rng(0)
    r = np.array([raycast(room, (5.0, 4.0, 0.0), n_beams=1, angle_min=0.0, rng=rng).ranges[0]
                  for _ in range(400)])
    assert r.mean() == pytest.approx(5.0, abs=0.005) and r.std() == pytest.approx(0.026, rel=0.15)


def test_trajectory_odometry_and_log():
    tr = waypoint_trajectory([(2, 2), (8, 2), (8, 6)], step=0.1)
    assert np.allclose(tr[0, :2], (2, 2)) and np.allclose(tr[-1, :2], (8, 6))
    assert np.abs(np.diff(tr[:, :2], axis=0)).max() <= 0.1 + 1e-9
    rng = np.random.default_rng(1)
    odo = drifting_odometry(tr, rng=rng)
    err = np.hypot(*(odo[-1, :2] - tr[-1, :2]))
    assert err > 0.05                         # it drifts
    exact = drifting_odometry(tr, rng=rng, noise=(0, 0, 0, 0), scale_error=0, heading_drift=0)
    np.testing.assert_allclose(exact[:, :2], tr[:, :2], atol=1e-9)
    events, truth = simulate_log(room_map(), tr, odo, rng=rng, scan_every=5)
    scans = [e for e in events if isinstance(e, ScanEvent)]
    assert len(scans) == len(truth) == math.ceil(len(tr) / 5)
    assert sum(isinstance(e, OdometryEvent) for e in events) == len(tr)
    assert all(a.t <= b.t for a, b in zip(events, events[1:]))


def test_corridor_is_closed():
    c = corridor_map(20.0, 2.0)
    scan = raycast(c, (10.0, 1.0, 0.0), n_beams=360, angle_min=-math.pi,
                   angle_increment=2 * math.pi / 360, noise=None, range_max=100)
    assert np.isfinite(scan.ranges).all()
