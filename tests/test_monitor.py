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
