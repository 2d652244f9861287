import pytest

from lfcs.gating import chi2_quantile
from lfcs.localization.monitor import LostTrackMonitor, MonitorParams


def test_flags_after_n_consecutive_high_nis_scans_and_recovers():
    mon = LostTrackMonitor(MonitorParams(consecutive=3, probability=0.99))
    high = chi2_quantile(0.99, 4) * 1.01
    assert [mon.update(high, 5, 2) for _ in range(3)] == [False, False, True]
    assert mon.update(high, 5, 2) is True
    assert mon.update(1.0, 5, 2) is False and mon.streak == 0


def test_an_interruption_resets_the_streak():
    mon = LostTrackMonitor(MonitorParams(consecutive=3))
    high = 1e6
    flags = [mon.update(v, 4, 2) for v in (high, high, 0.5, high, high)]
    assert not any(flags)


def test_unmatched_scans_count_but_empty_scans_do_not():
    mon = LostTrackMonitor(MonitorParams(consecutive=2, min_extracted=2))
    assert mon.update(0.0, 3, 0) is False
    assert mon.update(0.0, 0, 0) is False      # nothing seen: neither counts nor resets
    assert mon.streak == 1
    assert mon.update(0.0, 3, 0) is True
    off = LostTrackMonitor(MonitorParams(consecutive=1, count_unmatched=False))
    assert off.update(0.0, 9, 0) is False


def test_gate_grows_with_matched_lines():
    mon = LostTrackMonitor()
    assert mon.gate(1) == pytest.approx(chi2_quantile(0.999, 2))
    assert mon.gate(5) > mon.gate(1)


def test_coverage_collapse_is_suspect_whatever_the_lines_say():
    mon = LostTrackMonitor(MonitorParams(consecutive=2, min_coverage=0.3))
    assert mon.judge(0.5, 4, 4, coverage=0.9) is False
    assert mon.judge(0.5, 4, 4, coverage=0.29) is True      # lines fit, the scan does not
    assert mon.judge(0.0, 0, 0, coverage=0.1) is True       # no line at all: judged by points
    assert mon.judge(0.0, 0, 0, coverage=None) is None
    assert [mon.update(0.5, 4, 4, coverage=0.2) for _ in range(2)] == [False, True]
    assert mon.update(0.5, 4, 4, coverage=0.8) is False
    off = LostTrackMonitor(MonitorParams(min_coverage=0.0, realign=False))
    assert off.judge(0.5, 4, 4, coverage=0.0) is False and not off.uses_coverage


def test_judge_does_not_count_and_record_does():
    mon = LostTrackMonitor(MonitorParams(consecutive=1))
    assert mon.judge(1e6, 4, 2) is True and mon.streak == 0 and not mon.lost
    assert mon.record(True) is True and mon.streak == 1
    assert mon.record(None) is True                          # not judged: keeps the verdict
    assert mon.record(False) is False


def test_off_the_map_is_not_judged_unless_beams_cross_mapped_walls():
    mon = LostTrackMonitor(MonitorParams(min_coverage=0.3, max_see_through=0.1))
    assert mon.wants_see_through(4, 4, 0.2) and not mon.wants_see_through(4, 4, 0.5)
    assert not mon.wants_see_through(4, 4, None)
    assert mon.wants_see_through(8, 1, 0.5) and mon.wants_see_through(8, 0, None)  # lines
    assert not mon.wants_see_through(1, 0, 0.9)                # too few lines to judge
    assert mon.judge(0.5, 4, 1, coverage=0.1, see_through=0.05) is None    # off the map
    assert mon.judge(0.5, 4, 0, coverage=0.1, see_through=0.0) is None     # nothing matched
    assert mon.judge(0.5, 4, 1, coverage=0.1, see_through=0.3) is True     # contradicted
    assert mon.judge(0.5, 4, 1, coverage=0.1) is True                      # not measured
    assert mon.judge(1e6, 4, 1, coverage=0.1, see_through=0.0) is True     # lines fail the gate
    old = LostTrackMonitor(MonitorParams(min_coverage=0.3, off_map=False))
    assert not old.wants_see_through(4, 1, 0.1)
    assert old.judge(0.5, 4, 1, coverage=0.1) is True


def test_unmatched_lines_off_the_map_are_not_judged_either():
    mon = LostTrackMonitor(MonitorParams(min_coverage=0.3, max_see_through=0.1))
    assert mon.judge(0.5, 8, 1, coverage=0.6, see_through=0.0) is None    # new walls
    assert mon.judge(0.5, 8, 0, coverage=0.6, see_through=0.0) is None
    assert mon.judge(0.5, 8, 1, coverage=0.6, see_through=0.5) is True    # contradicted
    assert mon.judge(0.5, 8, 1, coverage=0.6) is True
    assert mon.judge(0.5, 8, 4, coverage=0.6) is False                    # explained
    assert mon.judge(0.5, 1, 0, coverage=0.6) is None                     # too few lines
