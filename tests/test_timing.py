"""Odometry interpolated at the scan time plus a laser-odometry offset; pose pairing."""

import numpy as np
import pytest

from lfcs.localization.mapbuild.posematch import match_by_ranges, match_by_time, ranges_key
from lfcs.localization.timing import interpolate_pose, odometry_at_scans
from lfcs.scans.scan import LaserScan, OdometryEvent, ScanEvent


def _scan(t):
    return ScanEvent(t, LaserScan(np.ones(3), -0.1, 0.1), (9.0, 9.0, 9.0))


def test_interpolate_wraps_the_heading():
    p = interpolate_pose([0.0, 1.0], [(0, 0, 3.0), (1, 2, -3.0)], 0.5)
    assert p[0] == pytest.approx(0.5) and p[1] == pytest.approx(1.0)
    assert abs(p[2]) == pytest.approx(np.pi, abs=1e-9)   # through pi, not through 0


@pytest.mark.parametrize("offset, expected_x", [(0.0, 1.5), (0.05, 2.0), (-0.05, 1.0)])
def test_scans_get_odometry_at_their_time_plus_offset(offset, expected_x):
    events = [OdometryEvent(0.1 * k, (10.0 * 0.1 * k, 0.0, 0.0)) for k in range(3)]
    events.insert(2, _scan(0.15))        # between the odometry at 0.1 and 0.2
    out = list(odometry_at_scans(events, offset))
    assert [type(e).__name__ for e in out] == [type(e).__name__ for e in events]
    assert [e.t for e in out] == [e.t for e in events]    # order kept
    scan = out[2]
    assert scan.odom_pose[0] == pytest.approx(expected_x)


def test_match_by_time_and_by_ranges():
    idx = match_by_time([1.0, 2.0, 3.5], [0.0, 1.004, 2.02], offset=0.0, tolerance=0.01)
    np.testing.assert_array_equal(idx, [1, -1, -1])
    idx = match_by_time([10.0, 11.0], [0.0, 1.0], offset=10.0)
    np.testing.assert_array_equal(idx, [0, 1])
    # two scans 4 ms apart near one pose: only the closer one gets it
    idx = match_by_time([5.001, 5.003, 5.005], [5.004], tolerance=0.01, unique=True)
    np.testing.assert_array_equal(idx, [-1, 0, -1])
    idx = match_by_time([5.001, 5.003, 5.005], [5.004], tolerance=0.01)
    np.testing.assert_array_equal(idx, [0, 0, 0])
    keys = [ranges_key([1.0, 2.0]), ranges_key([1.0, 2.001]), ranges_key([1.0, np.inf])]
    np.testing.assert_array_equal(match_by_ranges(keys[::-1] + [ranges_key([5.0])], keys),
                                  [2, 1, 0, -1])
