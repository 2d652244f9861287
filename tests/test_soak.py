"""The shortened soak of benchmarks/soak.py: 2,000 scans (500 s at 4 Hz) simulated and
localized as a stream in the 40 m paper room with 30 people, laser at 2.0 m."""

import importlib.util

from conftest import ROOT


def test_short_soak_no_lost_scan_consistent_nees_flat_memory():
    spec = importlib.util.spec_from_file_location("soak", ROOT / "benchmarks" / "soak.py")
    soak = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(soak)
    r = soak.soak(2000, seed=1)
    assert r["scans"] == 2000 and r["lost"] == 0 and r["pending_truth"] == 0
    lo, hi = r["band"]
    assert lo <= r["mean_nees"] <= hi, r
    assert r["rss_end_mb"] - r["rss_after_1000_mb"] < 5.0, r      # nothing kept per scan
    assert r["people_entered"] > 20                                # the crowd turns over
