"""Map building from posed scans: known answers on a simulated room, fusion statistics,
the geometric support rule."""

import math

import numpy as np
import pytest

from lfcs.simulation import simple as sm
from lfcs.localization.config import PipelineConfig, build_components
from lfcs.features import ObservedLines
from lfcs.geometry import angle_diff
from lfcs.localization.mapbuild.build import (FaceAccumulator, MapBuildParams, build_line_map,
                                              place_lines)
from lfcs.localization.mapbuild.fuse import fuse_faces, viewpoint_spread
from lfcs.plugins.manager import get_plugin_manager, load_registries


@pytest.fixture(scope="module")
def extractor():
    regs = load_registries(get_plugin_manager())
    return build_components(PipelineConfig(), regs).extractor.obj


def _one_line(rho, alpha, s, e, cov=None):
    return ObservedLines([rho], [alpha], [np.diag([1e-4, 1e-5]) if cov is None else cov], [50],
                         [s], [e])


def test_place_lines_puts_a_face_seen_ahead_in_the_map():
    # a wall 2 m ahead of a robot at (1, 1) heading +y: the map line y = 3, seen from below
    obs = _one_line(2.0, 0.0, (2.0, -1.0), (2.0, 1.0))
    rho, alpha, s, e = place_lines(obs, (1.0, 1.0, math.pi / 2))
    assert rho[0] == pytest.approx(3.0)
    assert alpha[0] == pytest.approx(math.pi / 2)
    np.testing.assert_allclose(s[0], (2.0, 3.0), atol=1e-12)
    np.testing.assert_allclose(e[0], (0.0, 3.0), atol=1e-12)


def test_room_from_true_poses_recovers_every_wall(extractor):
    rng = np.random.default_rng(3)
    room = sm.room_map(pillars=())
    path = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6), (2, 6)], step=0.1)
    scans = [(k * 1.0, extractor.extract(sm.raycast(room, p, rng=rng)), p)
             for k, p in enumerate(path[::3])]
    built = build_line_map(scans)
    assert len(built) == len(room)
    for i in range(len(room)):          # each true face has one built face on it
        d = np.abs(angle_diff(built.alpha, room.alpha[i])) + np.abs(built.rho - room.rho[i])
        j = int(np.argmin(d))
        assert abs(built.rho[j] - room.rho[i]) < 0.01
        assert abs(angle_diff(built.alpha[j], room.alpha[i])) < 0.003
        np.testing.assert_allclose(built.normal[j], room.normal[i], atol=0.01)
        assert built.lengths[j] > 0.8 * room.lengths[i]
        assert np.all(np.linalg.eigvalsh(built.covariance[j]) > 0)


def test_two_faces_of_a_thin_wall_stay_apart():
    acc = FaceAccumulator()
    for k in range(5):  # the line y = 0 seen from below (alpha = +pi/2) and from above
        acc.add(k * 10.0, [0.0], [math.pi / 2], [(0.0, 0.0)], [(2.0, 0.0)], [50],
                origin=(0.5 * k, -1.0))
        acc.add(k * 10.0 + 5, [0.0], [-math.pi / 2], [(2.0, 0.0)], [(0.0, 0.0)], [50],
                origin=(0.5 * k, 1.0))
    m = acc.to_linemap()
    assert len(m) == 2
    assert sorted(np.round(m.normal[:, 1]).tolist()) == [-1.0, 1.0]


def test_fusion_covariance_is_the_spread_of_the_observations():
    rng = np.random.default_rng(5)
    n, sd = 400, 0.01
    off = rng.normal(0, sd, n)          # the wall y = 1 + off, seen from below, from x = 0..4
    t = np.arange(n) * 10.0
    start = np.stack([np.zeros(n), 1 + off], 1)
    end = np.stack([np.full(n, 4.0), 1 + off], 1)
    seen_from = np.stack([np.arange(n) % 5 * 1.0, np.zeros(n)], 1)
    p = MapBuildParams(covariance="mean", pose_sigma_xy=0.0, pose_sigma_theta=0.0)
    m = fuse_faces(t, np.zeros(n, int), 1 + off, np.full(n, math.pi / 2), start, end,
                   np.ones(n), p, origin=seen_from)
    assert len(m) == 1
    # rho at the centroid (2, 1): var(off) / 17 (+ floor): the viewpoints span 4 m, 1 + 4 // 0.25
    # distinct ones; carried to the origin, the alpha variance (floor only: every
    # observation has alpha = pi/2) adds (2 m)^2 var(alpha)
    expected = off.var() * n / (n - 1) / 17 + p.rho_variance_floor + 4.0 * p.alpha_variance_floor
    assert m.covariance[0, 0, 0] == pytest.approx(expected, rel=1e-6)
    assert m.rho[0] == pytest.approx(1 + off.mean(), abs=1e-12)
    # by default: the spread of one observation
    q = MapBuildParams(pose_sigma_xy=0.0, pose_sigma_theta=0.0)
    one = fuse_faces(t, np.zeros(n, int), 1 + off, np.full(n, math.pi / 2), start, end,
                     np.ones(n), q, origin=seen_from)
    assert one.covariance[0, 0, 0] == pytest.approx(off.var() * n / (n - 1) + 5e-6, rel=1e-6)
    # the placing poses' shared error: seen from the centroid (no lever arm) it adds
    # sigma_xy^2 to rho and sigma_theta^2 to alpha, at the centroid
    r = MapBuildParams(pose_sigma_xy=0.03, pose_sigma_theta=0.01, min_baseline=0.0)
    origin = np.tile([2.0, 0.0], (n, 1))     # below the centroid (2, 1), one viewpoint
    both = fuse_faces(t, np.zeros(n, int), 1 + off, np.full(n, math.pi / 2), start, end,
                      np.ones(n), r, origin=origin)
    c = np.array([2.0, 1 + off.mean()])
    J = np.array([[1.0, -c[0]], [0.0, 1.0]])       # lines_from_frame at c, alpha = pi/2
    local = np.array([[off.var() * n / (n - 1) + 0.03 ** 2 + 1e-6, 0.0], [0.0, 0.01 ** 2 + 1e-6]])
    np.testing.assert_allclose(both.covariance[0], J @ local @ J.T, rtol=1e-6, atol=1e-12)


def test_viewpoint_spread_known_answer():
    # the face y = 1 seen from below (u = +y into it, v = -x along it), centred at (0, 1),
    # from (0, 0), (0.3, 0) and (0.3, -0.4): 0.3 m along, 0.4 m across -> 0.5 m baseline;
    # directions from the centre at 0, atan(0.3 / 1) and atan(0.3 / 1.4) off the normal
    origin = np.array([(0.0, 0.0), (0.3, 0.0), (0.3, -0.4)])
    baseline, view = viewpoint_spread(origin, np.array([(0.0, 1.0)]), np.array([math.pi / 2]),
                                      np.array([0]), np.zeros(3, int))
    assert baseline[0] == pytest.approx(0.5, abs=1e-12)
    assert view[0] == pytest.approx(math.atan(0.3), abs=1e-12)


def _wall_seen_from(acc, y, origins, length=2.0):
    """The wall ``y`` (0 <= x <= length), seen from below once from each origin."""
    for k, o in enumerate(origins):
        acc.add(k * 1.0, [y], [math.pi / 2], [(0.0, y)], [(length, y)], [40], origin=o)


@pytest.mark.parametrize("case, origins, length, kept", [
    ("two places 0.3 m apart", [(0.0, 0.0), (0.3, 0.0)], 2.0, True),
    ("once from each of 20 places along it", [(0.1 * k, 0.0) for k in range(20)], 2.0, True),
    ("50 times from one place (robot standing)", [(1.0, 0.0)] * 50, 2.0, False),
    ("two places 0.2 m apart, 5 m away", [(0.9, -4.0), (1.1, -4.0)], 2.0, False),
    ("two places 0.15 m apart, 0.5 m away: 0.30 rad", [(0.925, 0.5), (1.075, 0.5)], 2.0, True),
    ("from many places but 0.3 m long", [(0.1 * k, 0.0) for k in range(20)], 0.3, False),
])
def test_support_is_geometric(case, origins, length, kept):
    """A face is kept when seen from places 0.25 m apart or from directions 0.17 rad apart
    (and 0.4 m long) -- however many scans saw it."""
    acc = FaceAccumulator()
    _wall_seen_from(acc, 1.0, origins, length)
    assert len(acc.to_linemap()) == (1 if kept else 0), case


def test_support_does_not_depend_on_the_scan_rate(extractor):
    """A room driven once, scanned every 0.05 m or every 1 m: the same walls, because the
    rule asks for viewpoints, not for scans (5 observations 5 s apart dropped the sparse one)."""
    rng = np.random.default_rng(11)
    room = sm.room_map(pillars=())
    path = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6)], step=0.05)
    dense = [(k * 0.1, extractor.extract(sm.raycast(room, p, rng=rng)), p)
             for k, p in enumerate(path)]
    on_wall = []
    for scans in (dense, dense[::20]):
        built = build_line_map(scans)
        on_wall.append([built.lengths[(np.abs(angle_diff(built.alpha, room.alpha[i])) < 0.01)
                                      & (np.abs(built.rho - room.rho[i]) < 0.03)].sum()
                        for i in range(len(room))])
    dense_m, sparse_m = np.array(on_wall)
    assert np.all(dense_m > 0.5 * room.lengths)          # every wall (the laser looks ahead)
    assert np.all(sparse_m > 0.9 * dense_m), (dense_m, sparse_m)
