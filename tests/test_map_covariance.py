import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.geometry import lines_from_normals, segment_normals
from lfcs.mapping.map_covariance import endpoint_jacobians, face_covariances


def test_known_answer_horizontal_wall():
    # wall y = 2 from x = 1 to x = 5, free space below (normal -y): alpha = +pi/2, rho = 2
    cov = face_covariances([[1, 2]], [[5, 2]], [[0, -1]], sigma=0.02)[0]
    L, s2 = 4.0, 0.02 ** 2
    c = -3.0  # midpoint (3, 2) along (-sin a, cos a) = (-1, 0)
    assert np.isclose(cov[1, 1], 2 * s2 / L ** 2)
    assert np.isclose(cov[0, 0], s2 / 2 + c ** 2 * 2 * s2 / L ** 2)
    assert np.isclose(cov[0, 1], c * 2 * s2 / L ** 2) and cov[0, 1] == cov[1, 0]


def test_long_wall_has_smaller_angle_variance():
    cov = face_covariances([[0, 0], [0, 0]], [[1, 0], [10, 0]], [[0, 1], [0, 1]])
    assert np.isclose(cov[0, 1, 1] / cov[1, 1, 1], 100.0)


def test_per_face_sigma():
    cov = face_covariances([[0, 0]] * 2, [[2, 0]] * 2, [[0, 1]] * 2, sigma=[0.01, 0.03])
    assert np.isclose(cov[1, 1, 1] / cov[0, 1, 1], 9.0)


def rho_alpha(p):
    s, e = p[:2][None], p[2:][None]
    n = segment_normals(s, e)
    rho, alpha = lines_from_normals(s, n)
    return np.array([rho[0], alpha[0]])


pts = st.floats(-20, 20, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(st.tuples(pts, pts, pts, pts).filter(lambda p: np.hypot(p[2] - p[0], p[3] - p[1]) > 0.5))
def test_jacobian_matches_finite_differences(p):
    p = np.array(p, float)
    normal = segment_normals(p[None, :2], p[None, 2:])
    jac = endpoint_jacobians(p[None, :2], p[None, 2:], normal)[0]
    h = 1e-6
    num = np.empty((2, 4))
    for k in range(4):
        dp = np.zeros(4)
        dp[k] = h
        diff = rho_alpha(p + dp) - rho_alpha(p - dp)
        diff[1] = (diff[1] + np.pi) % (2 * np.pi) - np.pi
        num[:, k] = diff / (2 * h)
    assert np.allclose(jac, num, atol=1e-5 * max(1, np.abs(p).max()))
    cov = face_covariances(p[None, :2], p[None, 2:], normal, 0.02)[0]
    assert np.all(np.linalg.eigvalsh(cov) >= -1e-15)
    assert np.isclose(cov[1, 1], 2 * 0.02 ** 2 / np.sum((p[2:] - p[:2]) ** 2))


def test_flipped_face_flips_cross_covariance_only():
    a = face_covariances([[1, 2]], [[5, 2]], [[0, -1]])[0]
    b = face_covariances([[5, 2]], [[1, 2]], [[0, 1]])[0]
    assert np.isclose(a[0, 0], b[0, 0]) and np.isclose(a[1, 1], b[1, 1])
    assert np.isclose(a[0, 1], -b[0, 1])
