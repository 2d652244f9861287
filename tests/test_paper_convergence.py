"""lfcs.paper.convergence: known answers on synthetic error series (never, reaches and climbs
back, reaches and stays) and the spread of runs with "never" kept out of the mean."""

import numpy as np
import pytest

from lfcs.paper.convergence import convergence, spread


def test_never_reaches_is_none_not_zero():
    c = convergence([0.3, 0.2, 0.05, 0.02, 0.011], rate_hz=4.0)
    assert c == {"reach_s": None, "stay_s": None, "max_after_reach_m": None,
                 "climbs_back": False}


def test_reaches_and_climbs_back_never_stays():
    c = convergence([0.3, 0.005, 0.004, 0.02, 0.008, 0.015], rate_hz=4.0)
    assert c["reach_s"] == 0.25                # scan 1
    assert c["stay_s"] is None                 # the last scan is above 1 cm
    assert c["max_after_reach_m"] == 0.02 and c["climbs_back"]


def test_reaches_climbs_back_then_stays():
    c = convergence([0.3, 0.005, 0.02, 0.009, 0.002, 0.001], rate_hz=2.0)
    assert c["reach_s"] == 0.5 and c["stay_s"] == 1.5   # from scan 3 on
    assert c["max_after_reach_m"] == 0.02 and c["climbs_back"]


def test_reaches_and_stays():
    c = convergence([0.3, 0.1, 0.009, 0.004, 0.001], rate_hz=4.0)
    assert c["reach_s"] == c["stay_s"] == 0.5
    assert c["max_after_reach_m"] == 0.009 and not c["climbs_back"]


def test_under_from_the_first_scan():
    c = convergence(np.full(5, 0.001), rate_hz=4.0)
    assert c["reach_s"] == c["stay_s"] == 0.0 and not c["climbs_back"]


@pytest.mark.parametrize("threshold", [0.01, 0.05])
def test_threshold_is_strict(threshold):
    c = convergence([threshold, threshold, threshold], rate_hz=1.0, threshold_m=threshold)
    assert c["reach_s"] is None


def test_spread_keeps_never_out_of_the_mean():
    assert spread([1.0, None, 3.0]) == {"mean": 2.0, "std": 1.0, "count": 2, "never": 1}
    assert spread([None, None]) == {"mean": None, "std": None, "count": 0, "never": 2}
