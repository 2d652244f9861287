"""Coverage of a log by a map: known answers on a simulated room, the grid against brute force."""

import math

import numpy as np
from hypothesis import given, settings, strategies as st

from lfcs.linemap import LineMap
from lfcs.localization.mapbuild.coverage import points_on_map, scan_coverage
from lfcs.noise import PAPER_NOISE, point_covariances
from lfcs.simulation import simple as sm


def _walk(room, noise, seed=0):
    rng = np.random.default_rng(seed)
    poses = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6)], step=0.5)
    return [sm.raycast(room, p, rng=rng, noise=noise) for p in poses], poses


def test_every_point_of_exact_scans_is_on_the_map():
    room = sm.room_map(pillars=())
    scans, poses = _walk(room, None)
    cov = scan_coverage(scans, poses, room)
    assert cov.overall == 1.0 and cov.scan_median == 1.0
    assert cov.points == sum(int(np.isfinite(s.ranges).sum()) for s in scans)


def test_a_missing_wall_removes_exactly_its_points():
    room = sm.room_map(pillars=())
    scans, poses = _walk(room, None)
    on_wall_0 = in_corner = 0
    for s, p in zip(scans, poses):           # points on the wall y = 0 (face 0)
        pts = s.points()
        q = p[:2] + pts @ np.array([[math.cos(p[2]), math.sin(p[2])],
                                    [-math.sin(p[2]), math.cos(p[2])]])
        on = np.abs(q[:, 1]) < 1e-9
        on_wall_0 += int(on.sum())
        # near the corner (10, 0): within 3 sigma (the paper's noise, <= 0.03 m at these
        # ranges) of the wall x = 10, which is on the map
        in_corner += int(np.sum(on & (q[:, 0] > 10.0 - 3 * 0.03)))
    cov = scan_coverage(scans, poses, room.select(np.arange(1, len(room))))
    total = sum(len(s.points()) for s in scans)
    assert on_wall_0 > 50 and in_corner > 0
    assert cov.points == total
    assert (total - on_wall_0) / total < cov.overall <= (total - on_wall_0 + in_corner) / total


def test_noisy_scans_are_within_three_sigma():
    # the paper's noise: 99.7 % of the points within 3 sigma across the wall (corners less)
    room = sm.room_map(pillars=())
    scans, poses = _walk(room, PAPER_NOISE, seed=3)
    assert scan_coverage(scans, poses, room).overall > 0.99
    assert scan_coverage(scans, poses, room, n_sigma=0.5).overall < 0.5


def test_a_face_seen_from_behind_does_not_count():
    # one wall x = 5 facing -x (free side x < 5); a sensor at x = 8 sees its back
    wall = LineMap.from_faces(np.array([(5.0, -5.0)]), np.array([(5.0, 5.0)]),
                              np.array([(-1.0, 0.0)]))
    pts = np.array([(5.0, 0.0), (5.0, 1.0)])
    Q = point_covariances(np.array([3.0, 3.2]), np.array([0.0, 0.3]))
    front = points_on_map(pts, Q, np.array([(2.0, 0.0)] * 2), wall)
    back = points_on_map(pts, Q, np.array([(8.0, 0.0)] * 2), wall)
    assert front.all() and not back.any()


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2 ** 31 - 1))
def test_grid_lookup_equals_testing_every_face(seed):
    rng = np.random.default_rng(seed)
    n = 30
    start = rng.uniform(-20, 20, (n, 2))
    end = start + rng.normal(0, 4, (n, 2))
    normal = np.stack([-(end - start)[:, 1], (end - start)[:, 0]], 1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    lm = LineMap.from_faces(start, end, normal, covariance=np.tile(np.diag([4e-4, 1e-6]), (n, 1, 1)))
    k = rng.integers(0, n, 500)
    u = rng.uniform(-0.1, 1.1, 500)
    pts = start[k] + u[:, None] * (end[k] - start[k]) + rng.normal(0, 0.1, (500, 2))
    sensor = pts + rng.normal(0, 3, (500, 2))
    Q = point_covariances(np.hypot(*(pts - sensor).T), np.zeros(500))
    fast = points_on_map(pts, Q, sensor, lm)
    # brute force: every point against every face
    from lfcs.localization.mapbuild.coverage import _within

    i, f = np.divmod(np.arange(500 * n), n)
    slow = np.zeros(500, bool)
    slow[i[_within(pts[i], Q[i], sensor[i], f, lm, 3.0)]] = True
    np.testing.assert_array_equal(fast, slow)
    assert 0 < fast.sum() < 500
