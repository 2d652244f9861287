"""Theorem 1, the §6.2 ratio and the recomputed Tables 2 and 3."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.noise import line_covariances, point_covariances
from lfcs.paper.correcting_power import (PAPER_SCAN, TableSampling, centre_line_covariances,
                                         combined_covariance, correcting_power_table,
                                         covariance_ratio, triplet_covariances, triplet_ratios)
from lfcs.paper.tables import PAPER_TABLES, TABLE_ROWS, column_range


def _spd(rng, m):
    A = rng.normal(size=(m, m))
    return A @ A.T + 0.1 * np.eye(m)


def _kalman_update(P, H, R):
    """One textbook covariance update (Eqs. 22-24)."""
    K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
    return (np.eye(P.shape[0]) - K @ H) @ P


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(1, 3), n_state=st.integers(2, 4))
def test_theorem1_equals_two_sequential_kalman_updates(seed, m, n_state):
    rng = np.random.default_rng(seed)
    P, R, Q = _spd(rng, n_state), _spd(rng, m), _spd(rng, m)
    H = rng.normal(size=(m, n_state))
    two_steps = _kalman_update(_kalman_update(P, H, R), H, Q)
    one_step = _kalman_update(P, H, combined_covariance(R, Q))
    np.testing.assert_allclose(one_step, two_steps, rtol=1e-7, atol=1e-9)


def test_combined_covariance_is_harmonic_sum_and_batched():
    rng = np.random.default_rng(3)
    R = np.stack([_spd(rng, 2) for _ in range(5)])
    Q = np.stack([_spd(rng, 2) for _ in range(5)])
    Z = combined_covariance(R, Q)
    assert Z.shape == (5, 2, 2)
    expected = np.linalg.inv(np.linalg.inv(R) + np.linalg.inv(Q))
    np.testing.assert_allclose(Z, expected, rtol=1e-10)
    np.testing.assert_allclose(combined_covariance(np.eye(2), np.eye(2)), 0.5 * np.eye(2))


def test_eq20_split_of_one_line_keeps_rho_variance():
    # Eq. 20: rho-only, same points -> the combined R_rho_rho equals the single one.
    phi = np.deg2rad(np.arange(-20, 20.5, 0.5))
    r = 3.0 / np.cos(phi)
    pts = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)
    Q = point_covariances(r, phi)
    single = centre_line_covariances(pts, Q, [0.0])[0]
    parts = centre_line_covariances(pts, Q, [0.0, 0.0], offsets=[0, 30, len(phi)])
    rho_combined = combined_covariance(parts[0, :1, :1], parts[1, :1, :1])
    np.testing.assert_allclose(rho_combined[0, 0], single[0, 0], rtol=1e-12)
    # ...while the alpha variance grows (Eq. 21: deltas about each centre are smaller).
    alpha_combined = combined_covariance(parts[0, 1:, 1:], parts[1, 1:, 1:])
    assert alpha_combined[0, 0] > single[1, 1]


def test_centre_covariance_differs_from_origin_only_by_sigma_shift():
    # Symmetric points about the foot (sigma = 0): both formulations agree.
    phi = np.deg2rad(np.arange(-10, 10.5, 0.5))
    r = 4.0 / np.cos(phi)
    pts = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)
    Q = point_covariances(r, phi)
    np.testing.assert_allclose(centre_line_covariances(pts, Q, [0.0]),
                               line_covariances(pts, Q, [0.0]), rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("formulation", ["centre", "origin"])
def test_vectorized_triplets_match_explicit_points(formulation):
    rng = np.random.default_rng(11)
    for _ in range(25):
        rho = rng.uniform(2, 12)
        rho1, length = rng.uniform(1, rho), rng.uniform(2, 10)
        lateral, fraction = rng.uniform(-5, 5), rng.uniform(0.2, 0.8)
        Rj, R1, R2 = triplet_covariances(rho, rho1, length, lateral, fraction,
                                         formulation=formulation)
        expected = covariance_ratio(Rj, combined_covariance(R1, R2))
        fast = triplet_ratios(rho, rho1, length, lateral, fraction, formulation=formulation)
        np.testing.assert_allclose(fast, expected, rtol=1e-8)


def test_area_measure_is_sqrt_of_det_ratio():
    args = (6.0, np.array([3.0, 5.0]), 4.0, 1.0, 0.5)
    np.testing.assert_allclose(triplet_ratios(*args, measure="area") ** 2,
                               triplet_ratios(*args, measure="det"), rtol=1e-12)


def test_beam_span_counts_beams_of_the_paper_scan():
    # A 2 m line centred 4 m ahead spans atan(0.25) each side: 14.04 deg -> 57 beams.
    i0, i1 = PAPER_SCAN.beam_span(4.0, 2.0, 0.0)
    assert int(i1 - i0) == 2 * int(np.degrees(np.arctan(0.25)) / 0.5) + 1
    assert PAPER_SCAN.count == 361


@pytest.fixture(scope="module")
def tables():
    return {name: correcting_power_table(PAPER_TABLES[name]["columns"], TABLE_ROWS)
            for name in ("table2", "table3")}


def test_table3_within_tolerance_everywhere(tables):
    deviation = tables["table3"] - np.array(PAPER_TABLES["table3"]["values"])
    assert np.abs(deviation).max() <= 0.10, np.round(deviation, 3)


def test_table2_within_tolerance_for_ranges_from_2m_and_short_lines(tables):
    cols = [k for k, c in enumerate(PAPER_TABLES["table2"]["columns"]) if column_range(c)[1] == 2.0]
    rows = [k for k, e in enumerate(TABLE_ROWS) if e <= 6.0]
    assert len(cols) == 5 and len(rows) == 3
    deviation = tables["table2"] - np.array(PAPER_TABLES["table2"]["values"])
    assert np.abs(deviation[np.ix_(rows, cols)]).max() <= 0.10, np.round(deviation, 3)


def test_trends_single_line_better_except_long_lines_close(tables):
    t2 = tables["table2"]
    labels = PAPER_TABLES["table2"]["columns"]
    near = labels.index("2-1")
    assert np.all(np.diff(t2[:, near]) > 0)  # ratio grows with the length when close
    assert np.all(np.delete(t2, near, axis=1) < 1) and np.all(tables["table3"] < 1)
    # individual triplets above 1 exist only for long lines near the robot
    fr, lat = np.linspace(0.2, 0.8, 7), np.linspace(-5, 5, 11)
    for rho in (2.0, 6.0, 12.0):
        for length in (2.0, 10.0):
            g = np.meshgrid(np.linspace(1, rho, 11), lat, fr, indexing="ij")
            above = np.nanmax(triplet_ratios(rho, g[0], length, g[1], g[2])) > 1
            assert above == (rho == 2.0 and length == 10.0), (rho, length)


def test_table_sampling_changes_little():
    cols = ("12-4", "6-4")
    coarse = correcting_power_table(cols, sampling=TableSampling(5, 5, 5))
    fine = correcting_power_table(cols, sampling=TableSampling(15, 21, 13))
    assert np.abs(coarse - fine).max() < 0.05


def test_effective_noise_ratio_fits_every_cell():
    # The tables depend on the noise only through sigma_d / sigma_phi.  The stated
    # 26 mm / 0.125 deg (11.9 m) meets the acceptance bands; a ratio near 33 m
    # (e.g. sigma_phi = 0.125 deg / 2.75) brings *every* cell within 0.07 (see docs).
    from lfcs.noise import PolarNoise
    from lfcs.paper.correcting_power import ScanGeometry

    def max_dev(scan):
        return max(np.abs(correcting_power_table(PAPER_TABLES[n]["columns"], scan=scan)
                          - np.array(PAPER_TABLES[n]["values"])).max()
                   for n in ("table2", "table3"))

    def geometry(sigma_range, sigma_bearing):
        return ScanGeometry(PAPER_SCAN.angle_min, PAPER_SCAN.angle_increment, PAPER_SCAN.count,
                            PolarNoise(sigma_range=sigma_range, sigma_bearing=sigma_bearing))

    stated = PAPER_SCAN.noise.sigma_bearing
    assert max_dev(PAPER_SCAN) > 0.2  # long lines close to the robot, Table 2
    assert max_dev(geometry(0.026, stated / 2.75)) < 0.07
    # only the ratio matters
    np.testing.assert_allclose(
        correcting_power_table(("6-4",), scan=geometry(0.026, stated / 2.75)),
        correcting_power_table(("6-4",), scan=geometry(0.026 * 2.75, stated)), rtol=1e-9)
