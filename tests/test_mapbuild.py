"""Map building from posed scans: known answers on a simulated room, fusion statistics."""

import math

import numpy as np
import pytest

from lfcs.simulation import simple as sm
from lfcs.localization.config import PipelineConfig, build_components
from lfcs.features import ObservedLines
from lfcs.geometry import angle_diff
from lfcs.localization.mapbuild.build import (FaceAccumulator, MapBuildParams, build_line_map,
                                        fuse_faces, place_lines)
from lfcs.plugins import get_plugin_manager, load_registries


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
    acc = FaceAccumulator(MapBuildParams(min_observations=1, min_independent=1))
    for k in range(5):  # the line y = 0 seen from below (alpha = +pi/2) and from above
        acc.add(k * 10.0, [0.0, 0.0], [math.pi / 2, -math.pi / 2],
                [(0.0, 0.0), (2.0, 0.0)], [(2.0, 0.0), (0.0, 0.0)], [50, 50])
    m = acc.to_linemap()
    assert len(m) == 2
    assert sorted(np.round(m.normal[:, 1]).tolist()) == [-1.0, 1.0]


def test_fusion_covariance_is_the_spread_of_the_observations():
    rng = np.random.default_rng(5)
    n, sd = 400, 0.01
    off = rng.normal(0, sd, n)          # the wall y = 1 + off, seen from below, 10 s apart
    t = np.arange(n) * 10.0
    start = np.stack([np.zeros(n), 1 + off], 1)
    end = np.stack([np.full(n, 4.0), 1 + off], 1)
    p = MapBuildParams(covariance="mean", pose_sigma_xy=0.0, pose_sigma_theta=0.0)
    m = fuse_faces(t, np.zeros(n, int), 1 + off, np.full(n, math.pi / 2), start, end,
                   np.ones(n), p)
    assert len(m) == 1
    # rho at the centroid (2, 1): var(off) / n (+ floor); carried to the origin, the
    # alpha variance (floor only: every observation has alpha = pi/2) adds (2 m)^2 var(alpha)
    expected = off.var() * n / (n - 1) / n + p.rho_variance_floor + 4.0 * p.alpha_variance_floor
    assert m.covariance[0, 0, 0] == pytest.approx(expected, rel=1e-6)
    assert m.rho[0] == pytest.approx(1 + off.mean(), abs=1e-12)
    # by default: the spread of one observation
    q = MapBuildParams(pose_sigma_xy=0.0, pose_sigma_theta=0.0)
    one = fuse_faces(t, np.zeros(n, int), 1 + off, np.full(n, math.pi / 2), start, end,
                     np.ones(n), q)
    assert one.covariance[0, 0, 0] == pytest.approx(off.var() * n / (n - 1) + 5e-6, rel=1e-6)
    # the placing poses' shared error: seen from the centroid (no lever arm) it adds
    # sigma_xy^2 to rho and sigma_theta^2 to alpha, at the centroid
    r = MapBuildParams(pose_sigma_xy=0.03, pose_sigma_theta=0.01)
    origin = np.tile([off.mean() * 0 + 2.0, 0.0], (n, 1))     # below the centroid (2, 1)
    both = fuse_faces(t, np.zeros(n, int), 1 + off, np.full(n, math.pi / 2), start, end,
                      np.ones(n), r, origin=origin)
    c = np.array([2.0, 1 + off.mean()])
    J = np.array([[1.0, -c[0]], [0.0, 1.0]])       # lines_from_frame at c, alpha = pi/2
    local = np.array([[off.var() * n / (n - 1) + 0.03 ** 2 + 1e-6, 0.0], [0.0, 0.01 ** 2 + 1e-6]])
    np.testing.assert_allclose(both.covariance[0], J @ local @ J.T, rtol=1e-6, atol=1e-12)


def test_rarely_seen_or_short_faces_are_dropped():
    p = MapBuildParams(min_observations=5, min_independent=2, min_length=0.5)
    acc = FaceAccumulator(p)
    for k in range(4):                  # seen 4 times only
        acc.add(k * 10.0, [1.0], [math.pi / 2], [(0.0, 1.0)], [(2.0, 1.0)], [40])
    for k in range(10):                 # seen often but all within one second
        acc.add(k * 0.1, [3.0], [math.pi / 2], [(0.0, 3.0)], [(2.0, 3.0)], [40])
    for k in range(10):                 # seen often, independent, but 0.3 m long
        acc.add(k * 10.0, [5.0], [math.pi / 2], [(0.0, 5.0)], [(0.3, 5.0)], [40])
    assert len(acc.to_linemap()) == 0
