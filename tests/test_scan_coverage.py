"""Coverage by the map: of a scan (the 3-sigma test, facing sides, the constraint, the kernel)
and of a log (known answers on a simulated room)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.linemap import LineMap
from lfcs.localization.scan_coverage import (FaceField, map_fit, map_fit_numpy, scan_coverage,
                                             weakest_direction)
from lfcs.noise import PAPER_NOISE, PolarNoise, point_covariances, point_variance_along
from lfcs.scans.scan import LaserScan
from lfcs.simulation import simple as sm

ROOM = sm.room_map()
ROOM_FIELD = FaceField.build(ROOM)


def wall_ahead(distance=5.0):
    """One face across the x axis at ``x = distance``, free side towards the origin."""
    return LineMap.from_faces([[distance, -10.0]], [[distance, 10.0]], [[-1.0, 0.0]])


def one_beam(r):
    return LaserScan(np.array([r]), 0.0, math.radians(1.0))


def test_a_point_within_3_sigma_of_the_face_lies_on_it_beyond_does_not():
    field = FaceField.build(wall_ahead(5.0))
    sigma = math.sqrt(point_variance_along(5.0, 1.0, PAPER_NOISE))    # along the beam: 26 mm
    assert sigma == pytest.approx(0.026)
    for k, on in ((2.9, True), (-2.9, True), (3.1, False), (-3.1, False)):
        fit = map_fit(field, one_beam(5.0 + k * sigma), (0.0, 0.0, 0.0))
        assert fit.coverage == (1.0 if on else 0.0), k
    # the pose covariance widens the test: 0.1 m of x std lets a 0.2 m error through
    fit = map_fit(field, one_beam(5.2), (0.0, 0.0, 0.0), np.diag([0.01, 0.0, 0.0]))
    assert fit.coverage == 1.0


def test_a_face_seen_from_behind_never_explains_a_point():
    wall = wall_ahead(5.0)
    back = LineMap.from_faces([[5.0, 10.0]], [[5.0, -10.0]], [[1.0, 0.0]])    # its other face
    assert map_fit(FaceField.build(back), one_beam(5.0), (0.0, 0.0, 0.0)).coverage == 0.0
    both = LineMap.concatenate([back, wall])
    fit = map_fit(FaceField.build(both), one_beam(5.0), (0.0, 0.0, 0.0))
    assert fit.coverage == 1.0 and fit.face.tolist() == [1]


def test_room_scan_covered_at_its_pose_not_when_shifted():
    rng = np.random.default_rng(4)
    pose = np.array([3.0, 3.0, 0.3])
    scan = sm.raycast(ROOM, pose, rng=rng)
    assert map_fit(ROOM_FIELD, scan, pose).coverage > 0.97
    assert map_fit(ROOM_FIELD, scan, pose + (0.5, 0.3, 0.1)).coverage < 0.1
    empty = LaserScan(np.full(10, np.inf), 0.0, 0.1)
    assert map_fit(ROOM_FIELD, empty, pose).coverage == 0.0


def test_constraint_has_no_wall_along_a_corridor_axis_and_some_in_a_room():
    corridor = sm.corridor_map(length=60.0)
    scan = sm.raycast(corridor, (30.0, 1.0, 0.0), rng=np.random.default_rng(1), range_max=8.0)
    fit = map_fit(FaceField.build(corridor), scan, (30.0, 1.0, 0.0))
    wall, direction = weakest_direction(fit.constraint)
    assert fit.coverage > 0.95
    assert wall < 1e-9 and abs(direction[0]) == pytest.approx(1.0)          # along x
    assert np.trace(fit.constraint) > 2.0                                    # metres of wall
    room_scan = sm.raycast(ROOM, (3.0, 3.0, 0.3), rng=np.random.default_rng(2))
    assert weakest_direction(map_fit(ROOM_FIELD, room_scan, (3.0, 3.0, 0.3)).constraint)[0] > 2.0


@settings(max_examples=60, deadline=None)
@given(st.floats(1.0, 9.0), st.floats(1.0, 7.0), st.floats(-math.pi, math.pi),
       st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.2, 0.2),
       st.floats(0.0, 0.05), st.floats(0.0, 0.01))
def test_kernel_equals_the_numpy_reference(x, y, th, dx, dy, dth, sxy, sth):
    scan = sm.raycast(ROOM, (x, y, th), rng=np.random.default_rng(0))
    P = np.diag([sxy ** 2, (0.5 * sxy) ** 2, sth ** 2])
    P[0, 2] = P[2, 0] = 0.3 * sxy * sth
    pose = (x + dx, y + dy, th + dth)
    a, b = map_fit(ROOM_FIELD, scan, pose, P), map_fit_numpy(ROOM_FIELD, scan, pose, P)
    assert a.coverage == b.coverage
    assert np.array_equal(a.face, b.face) and np.array_equal(a.on_map, b.on_map)
    assert np.allclose(a.constraint, b.constraint, atol=1e-9)


def test_transparent_faces_are_not_indexed():
    glass = wall_ahead(5.0)
    glass = LineMap(**{**{k: getattr(glass, k) for k in glass.__dataclass_fields__},
                       "transparent": np.array([True])})
    assert map_fit(FaceField.build(glass), one_beam(5.0), (0.0, 0.0, 0.0)).coverage == 0.0


# -- the coverage of a log -----------------------------------------------------------------

def _walk(room, noise, seed=0):
    rng = np.random.default_rng(seed)
    poses = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6)], step=0.5)
    return [sm.raycast(room, p, rng=rng, noise=noise) for p in poses], poses


def test_every_point_of_exact_scans_of_a_log_is_on_the_map():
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


def test_noisy_scans_of_a_log_are_within_three_sigma():
    # the paper's noise: 99.7 % of the points within 3 sigma across the wall (corners less)
    room = sm.room_map(pillars=())
    scans, poses = _walk(room, PAPER_NOISE, seed=3)
    assert scan_coverage(scans, poses, room).overall > 0.99
    assert scan_coverage(scans, poses, room, n_sigma=0.5).overall < 0.5


def test_a_log_seen_from_behind_counts_nothing_and_max_range_is_no_point():
    # one wall x = 5 facing -x (free side x < 5): the same point seen from x = 2 and x = 8
    wall = wall_ahead(5.0)
    cov = scan_coverage([one_beam(3.0)] * 2, [(2.0, 0.0, 0.0), (8.0, 0.0, math.pi)], wall)
    assert cov.per_scan.tolist() == [1.0, 0.0] and cov.overall == 0.5 and cov.points == 2
    at_max = LaserScan(np.array([3.0, 8.0]), 0.0, math.radians(1.0), range_max=8.0)
    cov = scan_coverage([at_max], [(2.0, 0.0, 0.0)], wall)
    assert cov.points == 1 and cov.overall == 1.0
    none = scan_coverage([LaserScan(np.full(3, np.inf), 0.0, 0.1)], [(2.0, 0.0, 0.0)], wall)
    assert none.points == 0 and math.isnan(none.overall) and math.isnan(none.per_scan[0])
    assert math.isnan(scan_coverage([], np.zeros((0, 3)), wall).overall)


def test_past_a_faces_end_its_line_counts_for_the_pipeline_its_segment_for_a_log():
    short = LineMap.from_faces([[5.0, -1.0]], [[5.0, 1.0]], [[-1.0, 0.0]])    # x = 5, |y| <= 1
    beyond = LaserScan(np.array([math.hypot(5.0, 1.2)]), math.atan2(1.2, 5.0), 0.01)
    field = FaceField.build(short)
    assert map_fit(field, beyond, (0.0, 0.0, 0.0)).coverage == 1.0      # 0.2 m past the end
    assert map_fit_numpy(field, beyond, (0.0, 0.0, 0.0), to_segment=True).coverage == 0.0
    assert scan_coverage([beyond], [(0.0, 0.0, 0.0)], short).overall == 0.0


def _on_some_face_brute_force(points, sensor, cov, linemap, n_sigma):
    """Every point (M,) against every face: within ``n_sigma`` of the facing face segment."""
    s, e, n = linemap.start[None], linemap.end[None], linemap.normal[None]      # (1, F, 2)
    p, d = points[:, None], e - s
    u = np.clip(((p - s) * d).sum(-1) / (d * d).sum(-1), 0.0, 1.0)
    dist = np.linalg.norm(p - (s + u[..., None] * d), axis=-1)                 # (M, F)
    facing = ((sensor[:, None] - s) * n).sum(-1) > 0
    var_point = np.einsum("mfi,mij,mfj->mf", np.broadcast_to(n, dist.shape + (2,)), cov,
                          np.broadcast_to(n, dist.shape + (2,)))
    a = linemap.alpha[None]
    along = -points[:, :1] * np.sin(a) + points[:, 1:] * np.cos(a)
    C = linemap.covariance
    var_face = C[:, 0, 0] - 2 * along * C[:, 0, 1] + along ** 2 * C[:, 1, 1]
    return (facing & (dist <= n_sigma * np.sqrt(var_point + var_face))).any(axis=1)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2 ** 31 - 1))
def test_a_logs_coverage_equals_testing_every_point_against_every_face(seed):
    rng = np.random.default_rng(seed)
    n = 30
    start = rng.uniform(-20, 20, (n, 2))
    end = start + rng.normal(0, 4, (n, 2))
    normal = np.stack([-(end - start)[:, 1], (end - start)[:, 0]], 1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    lm = LineMap.from_faces(start, end, normal, covariance=np.tile(np.diag([4e-4, 1e-6]), (n, 1, 1)))
    poses = np.column_stack([rng.uniform(-20, 20, (6, 2)), rng.uniform(-math.pi, math.pi, 6)])
    rough = PolarNoise(sigma_range=3 * PAPER_NOISE.sigma_range,       # some points beyond 3 sigma
                       sigma_bearing=3 * PAPER_NOISE.sigma_bearing)
    scans = [sm.raycast(lm, p, n_beams=360, angle_min=-math.pi, angle_increment=math.pi / 180,
                        noise=rough, rng=rng) for p in poses]         # faces seen from both sides
    on = total = 0
    for scan, pose in zip(scans, poses):
        ok = scan.valid() & (scan.ranges < scan.range_max)
        r, phi = scan.ranges[ok], pose[2] + scan.bearings[ok]
        pts = pose[:2] + r[:, None] * np.column_stack([np.cos(phi), np.sin(phi)])
        c, s_ = math.cos(pose[2]), math.sin(pose[2])
        R = np.array([[c, -s_], [s_, c]])
        cov = R @ point_covariances(r, scan.bearings[ok], PAPER_NOISE) @ R.T
        hit = _on_some_face_brute_force(pts, np.broadcast_to(pose[:2], pts.shape), cov, lm, 3.0)
        on, total = on + int(hit.sum()), total + len(r)
    cov = scan_coverage(scans, poses, lm)
    assert cov.points == total and cov.overall == on / total
    assert 0 < on < total
