import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lfcs import geometry as g
from lfcs.errors import GeometryError

finite = st.floats(-50, 50, allow_nan=False)


def test_wrap_angle_range_and_scalar():
    a = g.wrap_angle(np.array([0, np.pi, -np.pi, 3 * np.pi, 7.0]))
    assert np.all(a >= -np.pi) and np.all(a < np.pi)
    assert isinstance(g.wrap_angle(4.0), float)
    assert g.wrap_angle(np.pi) == pytest.approx(-np.pi)
    below = np.nextafter(-np.pi, -np.inf)  # the mod rounds to 2 pi here
    assert -np.pi <= g.wrap_angle(below) < np.pi


def test_segment_known_answer_wall_north_of_origin():
    # wall along y = 2 from x=-1 to x=1, free space south (origin side): drawn right-to-left
    rho, alpha, n = g.lines_from_segments([[1, 2]], [[-1, 2]], "left")
    np.testing.assert_allclose(n, [[0, -1]], atol=1e-15)
    np.testing.assert_allclose(rho, [2.0])
    np.testing.assert_allclose(alpha, [np.pi / 2])
    a, b, c = g.implicit_from_lines(rho, alpha)
    # signed distance of the origin in front of the face is +2
    assert a[0] * 0 + b[0] * 0 + c[0] == pytest.approx(2.0)


def test_two_faces_are_opposite_orientations():
    r1, a1, _ = g.lines_from_segments([[0, 0]], [[3, 1]], "left")
    r2, a2, _ = g.lines_from_segments([[0, 0]], [[3, 1]], "right")
    assert r1[0] == pytest.approx(-r2[0])
    assert abs(g.angle_diff(a1[0], a2[0] + np.pi)) < 1e-12


def test_degenerate_segment_policy():
    with pytest.raises(GeometryError):
        g.segment_normals([[1, 1]], [[1, 1]])
    assert np.isnan(g.segment_normals([[1, 1]], [[1, 1]], on_degenerate="nan")).all()


@given(finite, finite, st.floats(-np.pi, np.pi), finite, finite, st.floats(-4, 4))
def test_frame_round_trip(rho, alpha, x, y, th, _):
    pose = (x, y, th)
    rf, af = g.lines_to_frame([rho], [alpha], pose)
    rb, ab = g.lines_from_frame(rf, af, pose)
    assert rb[0] == pytest.approx(rho, abs=1e-9)
    assert abs(g.angle_diff(ab[0], alpha)) < 1e-9


@given(finite, finite, st.floats(-np.pi, np.pi))
def test_frame_rho_is_signed_distance_of_pose(x, y, th):
    rho, alpha = np.array([1.5, -2.0]), np.array([0.3, 2.0])
    rf, _ = g.lines_to_frame(rho, alpha, (x, y, th))
    np.testing.assert_allclose(rf, g.signed_distance([x, y], rho, alpha), atol=1e-9)


def test_frame_jacobians_match_finite_differences():
    rho, alpha, pose = np.array([2.0]), np.array([0.7]), np.array([0.4, -1.2, 0.3])
    H, J = g.lines_to_frame_jacobians(alpha, pose)
    eps = 1e-6
    for k in range(3):
        dp = np.zeros(3)
        dp[k] = eps
        f1 = np.array(g.lines_to_frame(rho, alpha, pose + dp))[:, 0]
        f0 = np.array(g.lines_to_frame(rho, alpha, pose - dp))[:, 0]
        np.testing.assert_allclose((f1 - f0) / (2 * eps), H[0, :, k], atol=1e-6)
    d_alpha = (np.array(g.lines_to_frame(rho, alpha + eps, pose))[:, 0]
               - np.array(g.lines_to_frame(rho, alpha - eps, pose))[:, 0]) / (2 * eps)
    np.testing.assert_allclose(d_alpha, J[0, :, 1], atol=1e-6)


def test_transform_points_and_projection():
    p = g.transform_points([[1.0, 0.0]], (1.0, 2.0, np.pi / 2))
    np.testing.assert_allclose(p, [[1.0, 3.0]], atol=1e-12)
    assert g.project_on_line([[0.0, 5.0]], 0.0, 0.0)[0] == pytest.approx(5.0)


def test_rays_hit_the_first_segment_in_front_only():
    starts = np.array([[5.0, -1.0], [3.0, -1.0], [-2.0, -1.0]])
    ends = np.array([[5.0, 1.0], [3.0, 0.5], [-2.0, 1.0]])          # x = 5, x = 3 (low), x = -2
    d = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.6] / np.hypot(1.0, 0.6)])
    t, index = g.segment_hits(np.zeros(2), d, starts, ends)
    assert t[0] == pytest.approx(3.0) and index[0] == 1             # the nearer one, in front
    assert t[1] == np.inf and index[1] == -1                        # parallel to all: no hit
    # at x = 3 it passes y = 1.8 (above the low segment), at x = 5 y = 3: nothing
    assert t[2] == np.inf and index[2] == -1
    np.testing.assert_array_equal(g.segment_distances(np.zeros(2), d, starts, ends), t)
    assert g.segment_hits(np.zeros(2), d, np.zeros((0, 2)), np.zeros((0, 2)))[1].tolist() == [-1] * 3
