"""Unevenness index U, Upsilon, roughness indicators, time statistics and height ranking."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from lfcs.errors import GeometryError
from lfcs.scans.scan import LaserScan
from lfcs.scans.statistics import RunningStats, rank_heights
from lfcs.scans.unevenness import (INDICATORS, laser_scan_profile, polyline_chord,
                                   profile_deviation, roughness_indicators, scan_indicators,
                                   unevenness, unevenness_ratio, window_views)

ZIGZAG = np.array([[0, 0], [1, 1], [2, 0], [3, 1], [4, 0]], float)


def test_collinear_points_have_u_one():
    t = np.linspace(0, 1, 50)[:, None]
    pts = np.array([2.0, -1.0]) + t * np.array([3.0, 4.0])
    assert unevenness(pts) == pytest.approx(1.0, abs=1e-12)


def test_zigzag_known_answer():
    P, C, count = polyline_chord(ZIGZAG)
    assert (P, C, count) == (pytest.approx(4 * np.sqrt(2)), pytest.approx(4.0), 5)
    assert unevenness(ZIGZAG) == pytest.approx(np.sqrt(2))


def test_invalid_beam_policies():
    valid = np.array([True, True, False, True, True])
    # bridge: (0,0)-(1,1)-(3,1)-(4,0): sqrt2 + 2 + sqrt2
    P, C, n = polyline_chord(ZIGZAG, valid)
    assert P == pytest.approx(2 + 2 * np.sqrt(2)) and C == pytest.approx(4.0) and n == 4
    P_break, _, _ = polyline_chord(ZIGZAG, valid, invalid="break")
    assert P_break == pytest.approx(2 * np.sqrt(2))
    # NaN points are invalid whatever the mask says
    pts = ZIGZAG.copy()
    pts[2] = np.nan
    assert polyline_chord(pts)[0] == pytest.approx(2 + 2 * np.sqrt(2))


def test_degenerate_chord_policies():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], float)  # closed: C = 0
    assert np.isnan(unevenness(square))
    assert unevenness(square, degenerate="inf") == np.inf
    with pytest.raises(GeometryError, match="unbounded"):
        unevenness(square, degenerate="raise")
    assert np.isnan(unevenness(ZIGZAG[:1]))  # one point
    assert np.isnan(unevenness(ZIGZAG, np.zeros(5, bool)))


def test_batched_over_scans_and_windows():
    batch = np.stack([ZIGZAG, ZIGZAG * 2, ZIGZAG[::-1]])
    np.testing.assert_allclose(unevenness(batch), np.sqrt(2))
    wp, wv = window_views(ZIGZAG, np.ones(5, bool), 2)
    assert wp.shape == (3, 2, 2) and wv.tolist() == [[True, True], [True, True], [True, False]]
    # each 2-beam window is a straight step: U = 1 (the lone last point is degenerate)
    per_window = unevenness(wp, wv)
    np.testing.assert_allclose(per_window[:2], 1.0)
    assert np.isnan(per_window[2])
    windowed = scan_indicators(ZIGZAG, np.ones(5, bool), window=2)
    assert windowed[INDICATORS.index("U")] == pytest.approx(1.0)


def test_upsilon_eq3():
    assert unevenness_ratio(6.0, 4.0, 12.0, 5.0) == pytest.approx(0.5)
    assert unevenness_ratio(6.0, 4.0, 12.0, 5.0, equal_chords=False) == pytest.approx(0.625)


def test_profile_deviation_sign_and_nan():
    z = profile_deviation(ZIGZAG, np.array([True, True, True, True, False]))
    # chord from (0,0) to (3,1): distance of (1,1) is (1*1 - 3*1)/sqrt(10)... to the left
    u = np.array([3.0, 1.0]) / np.sqrt(10)
    expected = u[0] * ZIGZAG[:4, 1] - u[1] * ZIGZAG[:4, 0]
    np.testing.assert_allclose(z[:4], expected)
    assert np.isnan(z[4])


def test_indicators_on_known_profiles():
    # square wave +-1 over 8 samples: mean 0, Ra = Rq = 1, Rt = 2, HSC = 2 runs;
    # 5 parts of 8 samples are (0,1) (2,3) (4) (5,6) (7): only (5,6) = (1,-1) spans 2
    z = np.array([1, 1, -1, -1, 1, 1, -1, -1], float)
    Ra, Rq, Rt, Ry, hsc = roughness_indicators(z)
    assert (Ra, Rq, Rt, Ry, hsc) == (1.0, 1.0, 2.0, 2.0, 2.0)
    assert roughness_indicators(z, parts=4)[3] == 0.0  # parts (1,1) (-1,-1) ...
    # a single spike: Rt over the profile, Ry within the part holding it
    spike = np.zeros(10)
    spike[7] = 5.0
    Ra, Rq, Rt, Ry, hsc = roughness_indicators(spike, parts=5)
    assert Rt == 5.0 and Ry == 5.0 and hsc == 1
    assert Ra == pytest.approx(2 * 4.5 / 10) and Rq == pytest.approx(np.sqrt((9 * 0.25 + 4.5**2) / 10))
    # a linear ramp: Ry (one part) is a fifth of Rt
    ramp = np.arange(10.0)
    assert roughness_indicators(ramp, parts=5)[3] == 1.0 and roughness_indicators(ramp)[2] == 9.0
    # NaN samples are skipped, not counted as runs breaks
    gappy = np.array([1.0, np.nan, 1.0, -1.0, -1.0])
    assert roughness_indicators(gappy)[4] == 1
    assert np.all(np.isnan(roughness_indicators(np.array([np.nan, 1.0]))))


def test_flat_wall_scan_has_u_one_and_zero_roughness():
    bearings = np.linspace(-0.5, 0.5, 101)
    scan = LaserScan(3.0 / np.cos(bearings), -0.5, 0.01, 0.1, 10.0)
    row = scan_indicators(*laser_scan_profile(scan))
    assert row[0] == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(row[3:7], 0.0, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(arrays(float, (12, 2), elements=st.floats(-10, 10)), st.floats(0.1, 10))
def test_u_at_least_one_and_scale_invariant(points, scale):
    U = unevenness(points)
    if np.isfinite(U):
        assert U >= 1 - 1e-9
        # scale invariance holds while the scaled chord stays above the degenerate-chord
        # policy's 1 mm (below it U is NaN by design)
        _, chord, _ = polyline_chord(points)
        assume(chord * min(scale, 1.0) > 2e-3)
        assert unevenness(points * scale) == pytest.approx(U, rel=1e-7)


def test_running_stats_match_numpy_and_skip_nan():
    rng = np.random.default_rng(5)
    x = rng.normal(3.0, 2.0, size=(200, 3))
    x[::7, 1] = np.nan
    stats = RunningStats(3)
    for row in x[:50]:
        stats.update(row)
    stats.update(x[50:])  # a batch
    np.testing.assert_allclose(stats.mean, np.nanmean(x, axis=0))
    np.testing.assert_allclose(stats.variance(), np.nanvar(x, axis=0))
    np.testing.assert_allclose(stats.variance(ddof=1), np.nanvar(x, axis=0, ddof=1))
    assert stats.count.tolist() == [200, 200 - len(range(0, 200, 7)), 200]
    assert np.all(np.isnan(RunningStats(2).variance()))


def test_rank_heights_lowest_mean_then_lower_variance():
    ranked = rank_heights([(0.1, 3.0, 0.5), (0.9, 2.0, 0.4), (2.0, 1.2, 0.01), (1.5, 1.2, 0.2),
                           (0.5, float("nan"), 0.0)])
    assert [r.height for r in ranked] == [2.0, 1.5, 0.9, 0.1, 0.5]
    assert [r.rank for r in ranked] == [1, 2, 3, 4, 5]
    # with a tolerance, near-equal means tie and the steadier height wins
    tol = rank_heights([(1.0, 1.20, 0.3), (2.0, 1.21, 0.01)], tie_tolerance=0.05)
    assert tol[0].height == 2.0
