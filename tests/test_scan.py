import numpy as np

from lfcs.features import ObservedLines
from lfcs.scans.scan import LaserScan


def test_valid_mask_counts_every_kind_of_invalid():
    scan = LaserScan([1.0, np.nan, np.inf, 0.0, 0.05, 50.0, 2.0], -0.3, 0.1,
                     range_min=0.1, range_max=30.0)
    assert scan.valid().tolist() == [True, False, False, False, False, False, True]
    assert scan.invalid_count() == 5
    np.testing.assert_allclose(scan.points(), [[np.cos(-0.3), np.sin(-0.3)],
                                               [2 * np.cos(0.3), 2 * np.sin(0.3)]])
    assert abs(scan.angle_max - 0.3) < 1e-12


def test_scan_does_not_alias_caller_array():
    r = np.ones(5)
    scan = LaserScan(r, 0, 0.1)
    r[0] = 7
    assert scan.ranges[0] == 1 and not scan.ranges.flags.writeable


def test_observed_lines_select_and_lengths():
    obs = ObservedLines([1, 2], [0, 1], np.tile(np.eye(2), (2, 1, 1)), [5, 6],
                        [[1, -1], [0, 0]], [[1, 1], [3, 4]])
    np.testing.assert_allclose(obs.lengths, [2, 5])
    assert len(obs.select(obs.n_points > 5)) == 1 and len(ObservedLines.empty()) == 0
