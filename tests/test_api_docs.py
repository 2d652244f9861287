"""The API reference for plugin authors builds from the docstrings with warnings as errors."""

import subprocess
import sys

import pytest
from conftest import ROOT

pytest.importorskip("sphinx", reason="sphinx is in lfcs's test extra")


@pytest.mark.slow
def test_api_reference_builds_without_warnings(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "-q", "-b", "html",
                           str(ROOT / "docs" / "api"), str(tmp_path)],
                          capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, proc.stderr[-3000:]
    pages = {p.name: p.read_text() for p in tmp_path.glob("*.html")}
    for name, needles in {"data.html": ["LaserScan", "with_ranges", "LineMap", "ObservedLines"],
                          "contracts.html": ["ScanContext", "Matcher", "Registries",
                                             "lfcs_register_scan_filters", "PLUGIN_API"],
                          "kit.html": ["check_scan_filter", "lfcs_registries", "lfcs_run"]}.items():
        for needle in needles:
            assert needle in pages[name], (name, needle)
