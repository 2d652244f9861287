"""Weighted ML line fit: known answers, invariants and covariance consistency."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.gating import chi2_interval
from lfcs.geometry import angle_diff, wrap_angle
from lfcs.noise import PolarNoise, line_covariances, point_covariances
from lfcs.scans.linefit import fit_line, fit_lines


def _covs(points, noise=PolarNoise()):
    p = np.asarray(points, float)
    return point_covariances(np.hypot(p[:, 0], p[:, 1]), np.arctan2(p[:, 1], p[:, 0]), noise)


def test_known_answers_and_orientation_towards_sensor():
    y = np.linspace(-1.0, 2.0, 30)
    wall_x3 = np.column_stack([np.full(30, 3.0), y])
    rho, alpha, cov = fit_line(wall_x3, _covs(wall_x3))
    assert rho == pytest.approx(3.0, abs=1e-12) and alpha == pytest.approx(0.0, abs=1e-12)
    below = np.column_stack([np.linspace(-2, 1, 25), np.full(25, -2.0)])
    rho, alpha, _ = fit_line(below, _covs(below))
    assert rho == pytest.approx(2.0, abs=1e-12) and alpha == pytest.approx(-np.pi / 2, abs=1e-12)
    behind = np.column_stack([np.full(20, -1.5), np.linspace(-1, 1, 20)])
    rho, alpha, _ = fit_line(behind, _covs(behind))  # u points from the sensor to the wall
    assert rho == pytest.approx(1.5, abs=1e-12) and abs(angle_diff(alpha, np.pi)) < 1e-12
    assert np.all(np.linalg.eigvalsh(cov) > 0)


def test_oblique_line_known_answer():
    rho0, alpha0 = 2.5, 0.7
    u, v = np.array([np.cos(alpha0), np.sin(alpha0)]), np.array([-np.sin(alpha0), np.cos(alpha0)])
    pts = rho0 * u + np.linspace(-1.5, 2.0, 40)[:, None] * v
    rho, alpha, _ = fit_line(pts, _covs(pts))
    assert rho == pytest.approx(rho0, abs=1e-12) and alpha == pytest.approx(alpha0, abs=1e-12)


def test_batched_fit_equals_separate_fits_and_covariance_is_eqs_13_18():
    rng = np.random.default_rng(3)
    a = np.column_stack([np.full(30, 3.0), np.linspace(-1, 2, 30)]) + rng.normal(0, 0.02, (30, 2))
    b = np.column_stack([np.linspace(-2, 1, 20), np.full(20, -1.5)]) + rng.normal(0, 0.02, (20, 2))
    pts = np.vstack([a, b])
    Q = _covs(pts)
    rho, alpha, cov = fit_lines(pts, Q, [0, 30, 50])
    for k, (lo, hi) in enumerate([(0, 30), (30, 50)]):
        r1, a1, c1 = fit_line(pts[lo:hi], Q[lo:hi])
        assert rho[k] == pytest.approx(r1, abs=1e-12) and alpha[k] == pytest.approx(a1, abs=1e-12)
        np.testing.assert_allclose(cov[k], c1, rtol=1e-10)
    np.testing.assert_allclose(cov, line_covariances(pts, Q, alpha, [0, 30, 50]), rtol=1e-12)


def test_ml_fit_is_a_stationary_point_of_the_likelihood():
    rng = np.random.default_rng(5)
    phi = np.linspace(0.2, 0.9, 60)
    d = 4.0 / np.cos(phi - 0.1) + rng.normal(0, 0.026, 60)
    pts = np.column_stack([d * np.cos(phi), d * np.sin(phi)])
    Q = point_covariances(d, phi)
    rho, alpha, _ = fit_line(pts, Q, iterations=4)

    def objective(r, a):  # sum r^2 / (u^T Q u), the concentrated ML criterion
        u = np.array([np.cos(a), np.sin(a)])
        return np.sum((pts @ u - r) ** 2 / np.einsum("i,nij,j->n", u, Q, u))

    best = objective(rho, alpha)
    for dr, da in [(1e-4, 0), (-1e-4, 0), (0, 1e-5), (0, -1e-5), (1e-4, 1e-5), (-1e-4, -1e-5)]:
        assert objective(rho + dr, alpha + da) > best


def test_bad_offsets_rejected():
    pts = np.zeros((4, 2)) + [[1, 0], [1, 1], [1, 2], [1, 3]]
    with pytest.raises(ValueError):
        fit_lines(pts, _covs(pts), [0, 3])
    assert fit_lines(pts, _covs(pts), [0])[0].shape == (0,)


def _simulate_lines(rng, count, noise):
    """Beams hitting known lines with sigma_d / sigma_phi noise; varied geometry."""
    pts, covs, offsets, truth = [], [], [0], []
    while len(truth) < count:
        rho, alpha = rng.uniform(0.5, 8.0), rng.uniform(-np.pi, np.pi)
        step = np.deg2rad(rng.choice([0.25, 0.5, 1.0]))
        phi = alpha + rng.uniform(-1.1, 1.1) + step * (np.arange(rng.integers(10, 200)) - 50)
        phi = phi[np.cos(phi - alpha) > 0.3]  # incidence up to ~72 deg
        if phi.size < 10 or rho * (np.tan(phi[-1] - alpha) - np.tan(phi[0] - alpha)) < 0.5:
            continue
        true_phi = phi + rng.normal(0, noise.sigma_bearing, phi.size)
        d = rho / np.cos(true_phi - alpha) + rng.normal(0, noise.sigma_range, phi.size)
        pts.append(np.column_stack([d * np.cos(phi), d * np.sin(phi)]))
        covs.append(point_covariances(d, phi, noise))
        offsets.append(offsets[-1] + phi.size)
        truth.append((rho, alpha))
    return np.vstack(pts), np.concatenate(covs), np.array(offsets), np.array(truth)


def test_covariance_consistency_against_simulated_truth():
    """Mean NEES of (rho, alpha) over 2,000 noisy lines in the 95 % band of 2 dof.

    The sum of N independent chi2_2 NEES values is chi2_{2N}: the band of the
    mean is the exact chi2_{2N} 2.5 % / 97.5 % quantiles divided by N.  The
    errors normalised by their standard deviations have means within 3
    standard errors (3 / sqrt(N)) of zero: the fit is unbiased.
    """
    rng = np.random.default_rng(2024)
    noise = PolarNoise()
    n_lines = 2000
    pts, covs, offsets, truth = _simulate_lines(rng, n_lines, noise)
    rho, alpha, cov = fit_lines(pts, covs, offsets)
    err = np.column_stack([rho - truth[:, 0], angle_diff(alpha, truth[:, 1])])
    nees = np.einsum("ni,nij,nj->n", err, np.linalg.inv(cov), err)
    lo, hi = chi2_interval(0.95, 2 * n_lines)
    assert lo / n_lines <= nees.mean() <= hi / n_lines, (nees.mean(), lo / n_lines, hi / n_lines)
    z = err / np.sqrt(np.stack([cov[:, 0, 0], cov[:, 1, 1]], 1))
    assert np.all(np.abs(z.mean(0)) < 3.0 / np.sqrt(n_lines)), z.mean(0)
    assert np.all(np.abs(z.std(0) - 1.0) < 0.05)


coords = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), phi=st.floats(-np.pi, np.pi), rho0=st.floats(0.5, 8.0),
       alpha0=st.floats(-np.pi, np.pi))
def test_fit_invariant_under_permutation_and_rotation(seed, phi, rho0, alpha0):
    rng = np.random.default_rng(seed)
    u, v = np.array([np.cos(alpha0), np.sin(alpha0)]), np.array([-np.sin(alpha0), np.cos(alpha0)])
    n = int(rng.integers(5, 60))
    pts = rho0 * u + rng.uniform(-2, 2, n)[:, None] * v + rng.normal(0, 0.02, (n, 2))
    rho, alpha, cov = fit_line(pts, _covs(pts))
    perm = rng.permutation(n)
    r_p, a_p, c_p = fit_line(pts[perm], _covs(pts[perm]))
    assert r_p == pytest.approx(rho, abs=1e-9) and abs(angle_diff(a_p, alpha)) < 1e-9
    np.testing.assert_allclose(c_p, cov, rtol=1e-6)
    R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    rotated = pts @ R.T
    r_r, a_r, c_r = fit_line(rotated, _covs(rotated))
    assert r_r == pytest.approx(rho, abs=1e-9)
    assert abs(angle_diff(a_r, wrap_angle(alpha + phi))) < 1e-9
    np.testing.assert_allclose(c_r, cov, rtol=1e-6, atol=1e-15)
