import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.geometry import lines_from_segments
from lfcs.localization import ekf

# the wall x = 5 seen from the origin: free side x < 5, u = (1, 0)
WALL_RHO, WALL_ALPHA = 5.0, 0.0


def _spd(rng, n=3, scale=0.1):
    A = rng.normal(size=(n, n))
    return A @ A.T * scale + 1e-3 * np.eye(n)


def test_single_line_corrects_only_the_observable_direction():
    P = np.diag([1.0, 1.0, 0.1])
    R = np.diag([0.01, 0.001])
    truth = np.array([0.3, 0.4, 0.0])
    z = [[WALL_RHO - truth[0], 0.0]]
    out = ekf.update_lines([0.0, 0.0, 0.0], P, z, [R], [WALL_RHO], [WALL_ALPHA])
    # Kalman gain along x is P_xx / (P_xx + R_rr): a known answer
    assert out.x[0] == pytest.approx(0.3 * 1.0 / 1.01, rel=1e-12)
    assert out.x[1] == 0.0 and out.x[2] == 0.0          # y is not observed by this wall
    assert out.P[0, 0] == pytest.approx(0.01 / 1.01, rel=1e-12)
    assert out.P[1, 1] == 1.0                            # unchanged along the wall
    assert out.P[2, 2] == pytest.approx(0.1 * 0.001 / 0.101, rel=1e-12)
    assert out.accepted.tolist() == [True]
    assert out.d2[0] == pytest.approx(0.3**2 / 1.01)


def test_joseph_equals_standard_form_for_the_optimal_gain():
    rng = np.random.default_rng(0)
    for _ in range(20):
        P, R = _spd(rng), _spd(rng, 2, 0.01)
        H = rng.normal(size=(2, 3))
        x, z = rng.normal(size=3), rng.normal(size=2)
        x1, P1, nu, S = ekf.update(x, P, z, R, H)
        K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
        np.testing.assert_allclose(P1, (np.eye(3) - K @ H) @ P, atol=1e-12)
        np.testing.assert_allclose(x1, x + K @ (z - H @ x), atol=1e-12)
        np.testing.assert_allclose(S, H @ P @ H.T + R, atol=1e-12)


def test_joseph_form_stays_psd_with_a_suboptimal_gain_case():
    # near-singular prior: the short form (I - K H) P loses symmetry / PD; Joseph keeps it
    P = np.diag([1e6, 1e-6, 1e-6])
    H = np.array([[1.0, 0.0, 0.0]])
    x1, P1, _, _ = ekf.update(np.zeros(3), P, [1.0], [[1e-9]], H)
    assert np.allclose(P1, P1.T) and np.linalg.eigvalsh(P1).min() > 0


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 8), st.booleans())
def test_sequential_fast_path_equals_generic_update(seed, k, with_offset):
    rng = np.random.default_rng(seed)
    x, P = rng.normal(size=3), _spd(rng)
    offset = rng.normal(size=3) * 0.3 if with_offset else np.zeros(3)
    z = np.column_stack([rng.uniform(0.5, 8, k), rng.uniform(-3, 3, k)])
    R = np.array([_spd(rng, 2, 0.001) for _ in range(k)])
    mr, ma = rng.uniform(-8, 8, k), rng.uniform(-math.pi, math.pi, k)
    mc = np.array([_spd(rng, 2, 0.0001) for _ in range(k)])
    fast = ekf.update_lines(x, P, z, R, mr, ma, mc, offset=offset)
    xx, PP, total = x.copy(), P.copy(), 0.0
    for i in range(k):
        h, H, J = ekf.line_predictions(xx, mr[i:i + 1], ma[i:i + 1], offset)
        Rt = R[i] + J[0] @ mc[i] @ J[0].T
        xx, PP, nu, S = ekf.update(xx, PP, z[i], Rt, H[0], residual_fn=ekf.line_residual, hx=h[0])
        xx[2] = (xx[2] + math.pi) % (2 * math.pi) - math.pi
        total += nu @ np.linalg.solve(S, nu)
    np.testing.assert_allclose(fast.x, xx, atol=1e-9)
    np.testing.assert_allclose(fast.P, PP, atol=1e-9 * max(1.0, np.abs(PP).max()))
    assert fast.nis == pytest.approx(total, rel=1e-8)
    # symmetric positive definite afterwards
    assert np.array_equal(fast.P, fast.P.T) and np.linalg.eigvalsh(fast.P).min() > 0


def test_batch_equals_sequential_for_the_linear_model():
    # sensor at the robot origin and exact map: H does not depend on x, the filter is linear
    rng = np.random.default_rng(5)
    P = _spd(rng)
    mr, ma = np.array([5.0, 4.0, 3.0]), np.array([0.0, math.pi / 2, -2.5])
    z = np.column_stack([mr - 0.2, ma - 0.01])
    R = np.tile(np.diag([1e-3, 1e-4]), (3, 1, 1))
    seq = ekf.update_lines([0.1, 0.0, 0.0], P, z, R, mr, ma, mode="sequential")
    bat = ekf.update_lines([0.1, 0.0, 0.0], P, z, R, mr, ma, mode="batch")
    np.testing.assert_allclose(seq.x, bat.x, atol=1e-12)
    np.testing.assert_allclose(seq.P, bat.P, atol=1e-12)
    assert seq.nis == pytest.approx(bat.nis, rel=1e-9)


def test_gate_rejects_an_outlier_line_in_both_modes():
    P = np.diag([0.01, 0.01, 0.001])
    R = np.tile(np.diag([1e-3, 1e-4]), (2, 1, 1))
    z = [[5.0, 0.0], [2.0, math.pi / 2]]        # second: 2 m off where 4 m expected
    for mode in ("sequential", "batch"):
        out = ekf.update_lines([0, 0, 0], P, z, R, [5.0, 4.0], [0.0, math.pi / 2],
                               mode=mode, threshold=9.21)
        assert out.accepted.tolist() == [True, False]
        assert out.x[1] == pytest.approx(0.0, abs=1e-12)
        called = []
        ekf.update_lines([0, 0, 0], P, z, R, [5.0, 4.0], [0.0, math.pi / 2], mode=mode,
                         accept=lambda nu, S: called.append(nu.shape + S.shape) or True)
        assert called == [(2, 2, 2)] * 2


def test_angle_innovation_is_wrapped():
    P = np.diag([0.01, 0.01, 0.01])
    R = [np.diag([1e-3, 1e-3])]
    # map line at alpha = pi - 0.01 observed at -pi + 0.01: a 0.02 rad innovation, not 2 pi
    out = ekf.update_lines([0, 0, 0], P, [[3.0, -math.pi + 0.01]], R, [3.0], [math.pi - 0.01])
    assert abs(out.x[2]) < 0.03 and out.d2[0] < 1.0


def test_predict_linear_and_symmetric():
    F = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    x, P = ekf.predict([1.0, 2.0, 0.2], np.eye(3), F, np.eye(3) * 0.1)
    np.testing.assert_allclose(x, [1.1, 2.0, 0.2])
    np.testing.assert_allclose(P, F @ F.T + 0.1 * np.eye(3))
    assert np.array_equal(P, P.T)


def test_sensor_offset_jacobian_matches_finite_differences():
    x, off = np.array([1.0, -2.0, 0.7]), np.array([0.3, -0.1, 0.2])
    rho, alpha, _ = lines_from_segments(np.array([[4.0, -5.0]]), np.array([[4.0, 5.0]]), "right")
    _, H, _ = ekf.line_predictions(x, rho, alpha, off)
    num = np.zeros((2, 3))
    for j in range(3):
        d = np.zeros(3)
        d[j] = 1e-6
        num[:, j] = ekf.line_residual(ekf.line_predictions(x + d, rho, alpha, off)[0][0],
                                      ekf.line_predictions(x - d, rho, alpha, off)[0][0]) / 2e-6
    np.testing.assert_allclose(H[0], num, atol=1e-7)


def test_unknown_mode():
    with pytest.raises(ValueError, match="sequential"):
        ekf.update_lines([0, 0, 0], np.eye(3), [[1, 0]], [np.eye(2)], [1], [0], mode="nope")


def test_precise_first_order_only_changes_the_processing_order():
    rng = np.random.default_rng(9)
    P = _spd(rng)
    mr, ma = np.array([5.0, 4.0, 3.0]), np.array([0.0, math.pi / 2, -2.5])
    z = np.column_stack([mr - 0.05, ma - 0.01])
    R = np.array([np.diag([1e-2, 1e-3]), np.diag([1e-4, 1e-5]), np.diag([1e-3, 1e-4])])
    idx = np.arange(3)
    table = ekf.line_table(mr, ma)
    first = ekf.update_indexed([0, 0, 0], P, z[:, 0].copy(), z[:, 1].copy(), R, idx, table, idx,
                               precise_first=True)
    order = [1, 2, 0]
    ref = ekf.update_lines([0, 0, 0], P, z[order], R[order], mr[order], ma[order])
    np.testing.assert_allclose(first.x, ref.x, atol=1e-12)
    np.testing.assert_allclose(first.d2[order], ref.d2, atol=1e-9)
