"""Scan filters: known answers for range gating, outliers and de-skewing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.plugins.manager import load_registries
from lfcs.plugins.registry import Registry
from lfcs.scans.filters import deskew, isolated_outliers, median_outliers, range_gate, sweep_poses
from lfcs.scans.scan import LaserScan
from lfcs.testing import check_scan_filter

INC = math.pi / 180


def wall_scan_while_moving(v, omega, dt, wall_x=2.0, n=181, range_max=30.0, inc=INC):
    """Exact ranges to the wall x = wall_x (reference frame of beam 0) while the
    sensor follows the constant-twist arc during the sweep (``inc < 0``: clockwise)."""
    angle_min = -math.copysign(math.pi / 2, inc)
    bearings = angle_min + inc * np.arange(n)
    pose = sweep_poses(dt * np.arange(n), v, omega)
    heading = pose[:, 2] + bearings
    with np.errstate(divide="ignore", invalid="ignore"):
        r = (wall_x - pose[:, 0]) / np.cos(heading)
    r = np.where((r > 0) & (r < range_max), r, np.nan)
    return LaserScan(r, angle_min, inc, 0.01, range_max, 7.0, dt)


def wall_x_of(scan):
    return scan.ranges * np.cos(scan.bearings)


def test_sweep_poses_known_arc():
    poses = sweep_poses([0.0, 1.0], v=1.0, omega=math.pi / 2)
    # a quarter circle of radius 2/pi
    np.testing.assert_allclose(poses[1], [2 / math.pi, 2 / math.pi, math.pi / 2], atol=1e-12)
    np.testing.assert_allclose(sweep_poses([2.0], 0.5, 0.0), [[1.0, 0.0, 0.0]])


def test_deskew_recovers_straight_wall_while_rotating():
    scan = wall_scan_while_moving(v=0.0, omega=1.5, dt=1e-3)
    skewed = wall_x_of(scan)
    assert np.nanmax(np.abs(skewed - 2.0)) > 0.1  # the raw scan is bent
    fixed = deskew(scan, 0.0, 1.5)
    x = wall_x_of(fixed)
    interior = np.isfinite(x) & (fixed.ranges < 20.0)
    assert interior.sum() > 150
    np.testing.assert_allclose(x[interior], 2.0, atol=1e-9)
    assert fixed.time_increment == 0.0 and fixed.stamp == scan.stamp


@pytest.mark.parametrize("inc", [INC, -INC])
def test_deskew_rotating_and_driving_recovers_wall(inc):
    scan = wall_scan_while_moving(v=0.8, omega=-0.7, dt=2e-3, inc=inc)
    fixed = deskew(scan, 0.8, -0.7)
    x = wall_x_of(fixed)
    interior = np.isfinite(x) & (fixed.ranges < 20.0)
    assert interior.sum() > 140
    np.testing.assert_allclose(x[interior], 2.0, atol=1e-9)


def test_deskew_reference_middle_moves_stamp_and_frame():
    dt = 1e-3
    scan = wall_scan_while_moving(v=0.5, omega=0.0, dt=dt)
    fixed = deskew(scan, 0.5, 0.0, reference="middle")
    assert fixed.stamp == pytest.approx(scan.stamp + 90 * dt)
    x = wall_x_of(fixed)
    ok = np.isfinite(x) & (fixed.ranges < 20.0)
    # at the middle beam the sensor has advanced 0.5 * 0.09 m towards the wall
    np.testing.assert_allclose(x[ok], 2.0 - 0.5 * 90 * dt, atol=1e-9)


def test_deskew_without_motion_only_normalises_invalid():
    scan = LaserScan([1.0, 0.0, np.inf, 2.0], -0.1, 0.05, 0.0, 10.0, 0.0, 0.0)
    out = deskew(scan, 1.0, 1.0)  # no time_increment: nothing to undo
    np.testing.assert_array_equal(out.ranges, [1.0, np.nan, np.nan, 2.0])


def test_deskew_does_not_bridge_depth_jumps():
    r = np.r_[np.full(20, 2.0), np.full(20, 6.0)]
    scan = LaserScan(r, -0.35, INC, 0.0, 30.0, 0.0, 1e-3)
    out = deskew(scan, 0.0, 0.3)
    # no range strictly between the foreground and the background is invented
    assert not np.any((out.ranges > 2.1) & (out.ranges < 5.9))


def test_range_gate_known_answer():
    scan = LaserScan([0.05, 0.5, 3.0, 9.0, 0.0, np.nan], 0.0, 0.1, 0.02, 8.0)
    out = range_gate(scan, 0.1, 5.0)
    np.testing.assert_array_equal(out.ranges, [np.nan, 0.5, 3.0, np.nan, np.nan, np.nan])
    np.testing.assert_array_equal(scan.ranges[:4], [0.05, 0.5, 3.0, 9.0])  # input intact


def test_isolated_outlier_removed_wall_kept():
    r = np.full(60, 3.0)
    r[30] = 1.0  # a single stray return in front of the wall
    scan = LaserScan(r, -0.5, INC, 0.0, 30.0)
    for out in (isolated_outliers(scan), median_outliers(scan)):
        assert np.isnan(out.ranges[30])
        assert np.count_nonzero(np.isnan(out.ranges)) == 1


def test_isolated_pair_is_kept_with_min_one_neighbour():
    r = np.full(60, 3.0)
    r[30:32] = 1.0  # two adjacent points: a thin object, not noise
    scan = LaserScan(r, -0.5, INC, 0.0, 30.0)
    out = isolated_outliers(scan, min_neighbours=1)
    assert np.all(np.isfinite(out.ranges))
    assert np.isnan(isolated_outliers(scan, min_neighbours=2).ranges[30])


@settings(max_examples=30, deadline=None)
@given(st.lists(st.one_of(st.floats(0.01, 40.0), st.just(0.0), st.just(math.nan)),
                min_size=1, max_size=80))
def test_filters_only_reject(ranges):
    scan = LaserScan(ranges, -1.0, 0.02, 0.0, 30.0)
    for out in (range_gate(scan, 0.1, 20.0), isolated_outliers(scan), median_outliers(scan)):
        kept = np.isfinite(out.ranges)
        np.testing.assert_array_equal(out.ranges[kept], scan.ranges[kept])
        assert np.all(scan.valid()[kept])


@pytest.fixture(scope="module")
def scan_filters() -> Registry:
    return load_registries().scan_filters


@pytest.mark.parametrize("name", ["range-gate", "outlier", "deskew"])
def test_builtin_filters_conform(scan_filters, name):
    assert name in scan_filters
    check_scan_filter(scan_filters.create(name))


def test_builtin_filter_params(scan_filters):
    gate = scan_filters.create("range-gate", {"min_range": 1.0, "max_range": 2.5})
    out = gate.apply(LaserScan([0.5, 1.5, 3.0], 0.0, 0.1, 0.0, 30.0))
    np.testing.assert_array_equal(out.ranges, [np.nan, 1.5, np.nan])
    median = scan_filters.create("outlier", {"method": "median", "half_width": 3})
    assert median.params.method == "median"
    from lfcs.errors import ConfigError

    with pytest.raises(ConfigError, match="max_range"):
        scan_filters.create("range-gate", {"min_range": 3.0, "max_range": 2.0})
    with pytest.raises(ConfigError, match="unknown_field|Extra inputs"):
        scan_filters.create("deskew", {"unknown_field": 1})


def test_deskew_component_uses_motion(scan_filters):
    scan = wall_scan_while_moving(v=0.0, omega=1.5, dt=1e-3)
    comp = scan_filters.create("deskew")
    fixed = comp.apply(scan, (0.0, 1.5))
    ok = np.isfinite(fixed.ranges) & (fixed.ranges < 20.0)
    np.testing.assert_allclose(wall_x_of(fixed)[ok], 2.0, atol=1e-9)
    np.testing.assert_array_equal(comp.apply(scan).ranges, scan.ranges)  # no motion known


@settings(max_examples=60, deadline=None)
@given(rho=st.floats(0.5, 5.0), alpha=st.floats(-math.pi, math.pi), v=st.floats(-1.5, 1.5),
       omega=st.floats(-2.0, 2.0), step_deg=st.floats(0.25, 1.0), fov=st.floats(0.2, 1.0),
       angle_min=st.floats(-math.pi, math.pi), clockwise=st.booleans())
def test_deskew_any_wall_any_twist(rho, alpha, v, omega, step_deg, fov, angle_min, clockwise):
    """Any straight wall, any constant twist, either scan direction: every beam inside a
    run of valid beams lies back on the wall (away from grazing incidence)."""
    inc = math.radians(step_deg) * (-1 if clockwise else 1)
    n = max(int(fov * 360 / step_deg), 3)
    dt = 0.02 / n
    heading = sweep_poses(dt * np.arange(n), v, omega)
    u = np.array([math.cos(alpha), math.sin(alpha)])
    h = heading[:, 2] + angle_min + inc * np.arange(n)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = (rho - heading[:, :2] @ u) / (np.cos(h) * u[0] + np.sin(h) * u[1])
    scan = LaserScan(np.where((r > 0) & (r < 30), r, np.nan), angle_min, inc, 0.0, 30.0, 0.0, dt)
    fixed = deskew(scan, v, omega)
    ok = fixed.valid()
    points = np.zeros((n, 2))
    points[ok] = fixed.points()
    interior = ok & np.r_[False, ok[:-1]] & np.r_[ok[1:], False]
    interior &= np.nan_to_num(fixed.ranges, nan=np.inf) < 2.5 * rho
    np.testing.assert_allclose(points[interior] @ u, rho, atol=1e-7)
