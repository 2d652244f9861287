"""Real Freiburg logs, end to end on a slice: build-map -> run -> evaluate (and fit-motion).

The first 330 s of the Intel Research Lab log (Kümmerle et al. 2009; data by D. Hähnel):
a map from the corrected scans of that time, the raw log's first 1,500 scans localized on
it with the default pipeline, scored on the benchmark relations inside the slice.  The
full-log figures are produced by ``benchmarks/bench_freiburg.py`` (docs/localization.md).
"""

import gzip
import json

import pytest

from conftest import run_cli, shared_file

INTEL_OFFSET = 976052857.337      # corrected-log stamps + this = raw-log stamps
INTEL_START = "-0.097248,-0.052526,0.047925"   # map pose of the first raw scan (README)


def _slice(src, dst, keep):
    """Copy the header and the lines ``keep(fields)`` accepts, stop at the first refused."""
    with gzip.open(src, "rt") as fh, open(dst, "w") as out:
        for line in fh:
            f = line.split()
            if f and f[0] in ("FLASER", "ODOM") and not keep(f):
                break
            out.write(line)


@pytest.fixture(scope="module")
def intel_slice(tmp_path_factory):
    d = tmp_path_factory.mktemp("intel")
    corr, raw = shared_file("logs/intel-corrected.clf.gz"), shared_file("logs/intel.clf.gz")
    rel = shared_file("logs/intel.relations")
    end = INTEL_OFFSET + 300.0
    _slice(corr, d / "corr.clf", lambda f: float(f[-3]) + INTEL_OFFSET < end + 30)
    _slice(raw, d / "raw.clf", lambda f: float(f[-3]) < end)
    lines = [l for l in rel.read_text().splitlines()
             if l.split() and float(l.split()[0]) < end and float(l.split()[1]) < end]
    (d / "slice.relations").write_text("\n".join(lines) + "\n")
    return d


@pytest.mark.realdata
def test_intel_slice_map_refine_run_evaluate(intel_slice, tmp_path):
    d = intel_slice
    start = tmp_path / "start.toml"    # the start pose is known: a tight initial covariance
    start.write_text("[ekf]\ninitial_covariance = [0.0025, 0.0025, 0.0003]\n")
    res = run_cli("build-map", d / "corr.clf", "--refine", "1", "--log", d / "raw.clf",
                  "--config", start, "-o", tmp_path / "map.json")
    assert res.code == 0, res
    # localized on the first map (corrected scans only: the corridor beyond x = 6.4 m is
    # missing, so 26 scans there find no map line), then rebuilt from all 1515 raw scans
    assert "refine 1: " in res.err and "of 1515 scans lost" in res.err
    res = run_cli("run", "--map", tmp_path / "map.json", "--log", d / "raw.clf", "--config",
                  start, "--initial-pose", INTEL_START, "--out", tmp_path / "t.csv", "-q")
    assert res.code == 0, res
    res = run_cli("evaluate", tmp_path / "t.csv", "--relations", d / "slice.relations",
                  "--json", tmp_path / "e.json")
    assert res.code == 0, res
    doc = json.loads((tmp_path / "e.json").read_text())
    r = doc["relations"]
    assert (r["used"], r["missing"]) == (169, 0)
    assert doc["lost"] == 0
    # measured 0.033 m / 0.35 deg (odometry alone: metres after a few minutes)
    assert r["trans_mean"] < 0.05 and r["rot_mean_deg"] < 0.7


@pytest.mark.realdata
def test_intel_slice_fit_motion_is_consistent(intel_slice, tmp_path):
    d = intel_slice
    res = run_cli("fit-motion", d / "raw.clf", "--poses", d / "corr.clf", "--poses-offset",
                  str(INTEL_OFFSET), "--no-bias")
    assert res.code == 0, res
    line = next(l for l in res.out.splitlines() if l.startswith("mean NEES"))
    before = float(line.split("before (odometry): ")[1].split(",")[0])
    after = float(line.split("after (odometry, fitted): ")[1].split(";")[0])
    lo, hi = (float(v) for v in line.split("[")[1].rstrip("]").split(","))
    assert lo <= after <= hi
    assert before < 3 * hi       # the default odometry model is not far off either
