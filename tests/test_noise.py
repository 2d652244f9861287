import numpy as np

from lfcs.noise import PolarNoise, line_covariances, point_covariances


def test_point_covariance_eq12_closed_form():
    noise = PolarNoise(sigma_range=0.03, sigma_bearing=0.01)
    d, phi = 4.0, 0.6
    Q = point_covariances([d], [phi], noise)[0]
    s, c = np.sin(phi), np.cos(phi)
    eq12 = (d**2 * 0.01**2 / 2) * np.array([[2 * s * s, -np.sin(2 * phi)], [-np.sin(2 * phi), 2 * c * c]]) \
        + (0.03**2 / 2) * np.array([[2 * c * c, np.sin(2 * phi)], [np.sin(2 * phi), 2 * s * s]])
    np.testing.assert_allclose(Q, eq12, rtol=1e-12)


def test_line_covariance_is_inverse_of_wls_information():
    rng = np.random.default_rng(0)
    pts = np.column_stack([np.full(30, 3.0), np.linspace(-1, 2, 30)])
    Q = point_covariances(np.hypot(*pts.T), np.arctan2(pts[:, 1], pts[:, 0]))
    R = line_covariances(pts, Q, [0.0])[0]
    # brute force: weighted least squares r = rho - s*dalpha with w = 1/Q_xx (alpha = 0 -> R axis = x)
    w = 1 / Q[:, 0, 0]
    X = np.column_stack([np.ones(30), -pts[:, 1]])
    np.testing.assert_allclose(R, np.linalg.inv(X.T @ (w[:, None] * X)), rtol=1e-10)
    assert R[1, 1] > 0 and rng is not None


def test_batched_offsets_equal_separate_calls():
    pts = np.column_stack([np.linspace(1, 3, 20), np.linspace(2, 1, 20)])
    Q = point_covariances(np.hypot(*pts.T), np.arctan2(pts[:, 1], pts[:, 0]))
    both = line_covariances(pts, Q, [0.4, 0.5], offsets=[0, 8, 20])
    np.testing.assert_allclose(both[0], line_covariances(pts[:8], Q[:8], [0.4])[0])
    np.testing.assert_allclose(both[1], line_covariances(pts[8:], Q[8:], [0.5])[0])


def test_longer_line_has_smaller_alpha_variance():
    def var_alpha(half):
        pts = np.column_stack([np.full(50, 3.0), np.linspace(-half, half, 50)])
        Q = point_covariances(np.hypot(*pts.T), np.arctan2(pts[:, 1], pts[:, 0]))
        return line_covariances(pts, Q, [0.0])[0, 1, 1]
    assert var_alpha(2.0) < var_alpha(0.5)
