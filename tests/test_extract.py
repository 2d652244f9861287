"""Split-and-merge extraction: synthetic rooms, seams, NaNs, kernel vs reference, real log."""

import math

import numpy as np
import pytest
from conftest import shared_file
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from lfcs.geometry import angle_diff
from lfcs.noise import PolarNoise, point_covariances
from lfcs.scans.extract import SplitMergeExtractor, SplitMergeParams, extract_lines, is_full_circle
from lfcs.scans.linefit import fit_lines
from lfcs.scans.scan import LaserScan


def cast(segments, angle_min, increment, n, origin=(0.0, 0.0)):
    """Noise-free ranges of beams hitting segments ``[[x0, y0, x1, y1], ...]``."""
    segments = np.asarray(segments, float)
    phi = angle_min + increment * np.arange(n)
    d = np.stack([np.cos(phi), np.sin(phi)], 1)
    a, b = segments[:, :2] - origin, segments[:, 2:] - segments[:, :2]
    den = d[:, None, 0] * b[None, :, 1] - d[:, None, 1] * b[None, :, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (a[None, :, 0] * b[None, :, 1] - a[None, :, 1] * b[None, :, 0]) / den
        u = (a[None, :, 0] * d[:, None, 1] - a[None, :, 1] * d[:, None, 0]) / den
    return np.where((t > 0) & (u >= -1e-12) & (u <= 1 + 1e-12), t, np.inf).min(1)


def noisy(ranges, rng, sigma=0.026):
    return ranges + rng.normal(0, sigma, ranges.shape)


ROOM = [[-2, -2.5, 3, -2.5], [3, -2.5, 3, 2], [3, 2, -2, 2]]  # three walls seen over 180 deg
ROOM_TRUTH = [(2.5, -np.pi / 2), (3.0, 0.0), (2.0, np.pi / 2)]


#: Noise-free scenes are extracted with a near-noiseless sensor model: under the paper's
#: 26 mm the points a chord split leaves at a corner are within noise of the wall.
EXACT = SplitMergeParams(noise=PolarNoise(sigma_range=0.001, sigma_bearing=1e-5))


def assert_lines(lines, truth, rho_tol, alpha_tol):
    assert len(lines) == len(truth), (lines.rho, lines.alpha)
    for k, (rho, alpha) in enumerate(truth):
        assert abs(lines.rho[k] - rho) <= rho_tol and abs(angle_diff(lines.alpha[k], alpha)) <= alpha_tol


def test_noise_free_room_exact_lines():
    scan = LaserScan(cast(ROOM, -np.pi / 2, np.pi / 180, 181), -np.pi / 2, np.pi / 180)
    lines = extract_lines(scan, EXACT)
    assert_lines(lines, ROOM_TRUTH, 1e-9, 1e-9)
    # start/end: extreme supporting points projected on the line, in scan order
    assert lines.start[1][0] == pytest.approx(3.0) and lines.start[1][1] < lines.end[1][1]
    assert np.all(lines.n_points >= 50) and np.all(np.linalg.eigvalsh(lines.covariance) > 0)


def test_noisy_room_lines_within_their_covariance():
    rng = np.random.default_rng(11)
    ranges = cast(ROOM, -np.pi / 2, np.pi / 360, 361)
    for _ in range(20):
        lines = extract_lines(LaserScan(noisy(ranges, rng), -np.pi / 2, np.pi / 360))
        assert len(lines) == 3
        for k, (rho, alpha) in enumerate(ROOM_TRUTH):
            sd = np.sqrt(np.diag(lines.covariance[k]))
            assert abs(lines.rho[k] - rho) < 5 * sd[0] + 0.01
            assert abs(angle_diff(lines.alpha[k], alpha)) < 5 * sd[1] + 0.01


def test_single_line_scene_matches_reference_fit_exactly():
    rng = np.random.default_rng(4)
    phi = np.linspace(-0.6, 0.8, 150)
    ranges = noisy(2.0 / np.cos(phi - 0.2), rng)
    scan = LaserScan(ranges, -0.6, 1.4 / 149)
    lines = extract_lines(scan)
    assert len(lines) == 1 and lines.n_points[0] == 150
    pts = scan.points()
    rho, alpha, cov = fit_lines(pts, point_covariances(ranges, scan.bearings), [0, 150])
    assert lines.rho[0] == pytest.approx(rho[0], abs=1e-10)
    assert lines.alpha[0] == pytest.approx(alpha[0], abs=1e-10)
    np.testing.assert_allclose(lines.covariance[0], cov[0], rtol=1e-8)


def square_room_360(n, angle_min, half=2.0, door=None):
    walls = [[-half, -half, half, -half], [half, -half, half, half], [half, half, -half, half],
             [-half, half, -half, -half]]
    if door is not None:  # a gap in the +x wall opening on far space
        walls[1:2] = [[half, -half, half, door[0]], [half, door[1], half, half],
                      [half + 5, -half, half + 5, half]]
    inc = 2 * np.pi / n
    return LaserScan(cast(walls, angle_min, inc, n), angle_min, inc)


@pytest.mark.parametrize("door", [None, (-0.3, 0.3)], ids=["closed-loop", "with-break"])
def test_wall_across_the_seam_of_a_360_scan_is_one_line(door):
    scan = square_room_360(720, -np.pi, door=door)  # the seam (+-pi) is mid-wall x = -2
    assert is_full_circle(len(scan), scan.angle_increment)
    lines = extract_lines(scan, EXACT)
    back = np.flatnonzero(np.abs(angle_diff(lines.alpha, np.pi)) < 1e-6)
    assert back.size == 1 and lines.rho[back[0]] == pytest.approx(2.0, abs=1e-9)
    assert lines.n_points[back[0]] >= 175  # all beams of that wall but the corners
    assert len(lines) == (4 if door is None else 6)


def test_noisy_seam_merge_by_chi2():
    rng = np.random.default_rng(9)
    scan = square_room_360(720, -np.pi)
    for _ in range(10):
        lines = extract_lines(scan.with_ranges(noisy(scan.ranges, rng)))
        assert len(lines) == 4, lines.alpha
    # without merging (impossible gate) the over-split seam wall stays in pieces
    strict = SplitMergeParams(merge_probability=1e-12, split_distance=0.02)
    assert len(extract_lines(scan.with_ranges(noisy(scan.ranges, rng)), strict)) > 4


def test_merge_restores_oversplit_wall():
    rng = np.random.default_rng(1)
    scan = LaserScan(noisy(cast(ROOM, -np.pi / 2, np.pi / 360, 361), rng), -np.pi / 2, np.pi / 360)
    fine = SplitMergeParams(split_distance=0.03)
    assert len(extract_lines(scan, fine)) == 3
    no_merge = SplitMergeParams(split_distance=0.03, merge_probability=1e-12)
    assert len(extract_lines(scan, no_merge)) > 3


def test_nan_laden_and_invalid_scans():
    rng = np.random.default_rng(2)
    ranges = cast(ROOM, -np.pi / 2, np.pi / 360, 361).copy()
    bad = rng.random(361) < 0.3
    ranges[bad] = rng.choice([np.nan, np.inf, 0.0, -1.0, 1e6], bad.sum())
    lines = extract_lines(LaserScan(ranges, -np.pi / 2, np.pi / 360), EXACT)
    assert_lines(lines, ROOM_TRUTH, 1e-9, 1e-9)
    assert len(extract_lines(LaserScan(np.full(181, np.nan), -np.pi / 2, np.pi / 180))) == 0
    assert len(extract_lines(LaserScan([], 0.0, 0.01))) == 0
    assert len(extract_lines(LaserScan([1.0, 1.0, np.nan], 0.0, 0.01))) == 0


def test_isolated_outlier_removed():
    ranges = cast(ROOM, -np.pi / 2, np.pi / 180, 181).copy()
    ranges[90] = 1.0  # a spike in the middle of the x = 3 wall
    lines = extract_lines(LaserScan(ranges, -np.pi / 2, np.pi / 180), EXACT)
    assert_lines(lines, ROOM_TRUTH, 1e-9, 1e-9)
    keep = extract_lines(LaserScan(ranges, -np.pi / 2, np.pi / 180),
                         EXACT.model_copy(update={"remove_isolated": False}))
    assert lines.n_points[1] >= 65  # one line over the spike
    assert len(keep) == 4 and np.allclose(keep.rho[1:3], 3.0)  # the spike cuts the run in two


def test_range_gate_min_points_and_min_length():
    scan = LaserScan(cast(ROOM, -np.pi / 2, np.pi / 180, 181), -np.pi / 2, np.pi / 180)
    assert len(extract_lines(scan, SplitMergeParams(range_max=2.9))) == 2  # x = 3 wall gated
    assert len(extract_lines(scan, SplitMergeParams(min_length=5.5))) == 0
    short = LaserScan([np.nan] * 50 + [2.0] * 5 + [np.nan] * 50, -0.5, 0.01)
    assert len(extract_lines(short, SplitMergeParams(min_points=6, min_length=0.0))) == 0


def test_high_resolution_scan_2000_beams():
    rng = np.random.default_rng(8)
    n, inc = 2000, 2 * np.pi / 2000
    walls = [[-4, -3, 5, -3], [5, -3, 5, 3], [5, 3, -4, 3], [-4, 3, -4, -3], [1, 1, 2, 1], [2, 1, 2, 2]]
    scan = LaserScan(noisy(cast(walls, -np.pi, inc, n), rng), -np.pi, inc, 0.0, 30.0)
    lines = extract_lines(scan)
    # the box face x = 2 is hidden behind its face y = 1; no wall is cut by its shadow
    assert len(lines) == 5 and lines.n_points.sum() > 1800
    np.testing.assert_allclose(np.sort(lines.rho), [1, 3, 3, 4, 5], atol=0.02)
    assert np.all(lines.rho >= 0) and np.all(np.isfinite(lines.covariance))


def test_params_are_validated_and_component_extracts():
    with pytest.raises(ValidationError):
        SplitMergeParams(gap=0.1)
    with pytest.raises(ValidationError):
        SplitMergeParams(range_min=5.0, range_max=4.0)
    params = SplitMergeParams(noise=PolarNoise(sigma_range=0.01))
    scan = LaserScan(cast(ROOM, -np.pi / 2, np.pi / 180, 181), -np.pi / 2, np.pi / 180)
    a = SplitMergeExtractor(params).extract(scan)
    b = extract_lines(scan, SplitMergeParams())
    assert np.all(a.covariance[:, 0, 0] < b.covariance[:, 0, 0])  # less noise, tighter lines
    from lfcs.plugins.manager import get_plugin_manager, load_registries

    extractor = load_registries(get_plugin_manager()).extractors.create("split-and-merge", {})
    assert len(extractor.extract(scan)) == 3


@pytest.mark.realdata
def test_every_tenth_intel_scan_extracts():
    from lfcs.io.logs.carmen import iter_carmen
    from lfcs.scans.scan import ScanEvent

    path = shared_file("logs/intel.clf.gz")
    counts, points = [], []
    for k, event in enumerate(e for e in iter_carmen(path) if isinstance(e, ScanEvent)):
        if k % 10:
            continue
        lines = extract_lines(event.scan)
        assert np.all(lines.rho >= 0) and np.all(np.linalg.eigvalsh(lines.covariance) > 0)
        counts.append(len(lines))
        points.extend(lines.n_points)
    assert len(counts) == 1364
    assert 3.0 < np.mean(counts) < 10.0 and min(points) >= 6, (np.mean(counts), np.mean(points))


@settings(max_examples=25, deadline=None)
@given(shift=st.integers(0, 719), door=st.booleans())
def test_rotating_a_360_scan_rotates_its_lines(shift, door):
    """Rolling a 360 deg scan by k beams is the scene turned by -k steps: same lines, alpha - k dphi.

    Equal to 1e-4: exact ties of the farthest point (a chord parallel to a
    wall) break differently after rotation, and a corner point within the
    split threshold of a wall (4 sigma = 4 mm here) may then join it, which
    moves a line of >= 130 points by up to ~4e-5 (measured: 3e-5 m and 2e-5 rad
    at shifts 74, 75, 441 and 442 of 720).
    """
    walls = [[-2.3, -1.7, 3.1, -1.7], [3.1, -1.7, 3.1, 2.6], [3.1, 2.6, -2.3, 2.6],
             [-2.3, 2.6, -2.3, -1.7]]  # no corner on a beam: no ties in the farthest point
    if door:
        walls[1:2] = [[3.1, -1.7, 3.1, -0.2], [3.1, 0.4, 3.1, 2.6], [8.0, -3.0, 8.0, 3.0]]
    scan = LaserScan(cast(walls, -np.pi, np.pi / 360, 720), -np.pi, np.pi / 360)
    base = extract_lines(scan, EXACT)
    rolled = extract_lines(scan.with_ranges(np.roll(scan.ranges, -shift)), EXACT)
    assert len(rolled) == len(base)
    turned = angle_diff(base.alpha, shift * scan.angle_increment)
    for rho, alpha in zip(rolled.rho, rolled.alpha):
        match = np.abs(angle_diff(turned, alpha)) < 1e-4
        assert match.any() and np.min(np.abs(base.rho[match] - rho)) < 1e-4
