"""``lfcs run --mcap`` / ``lfcs simulate --mcap`` through the CLI: the recording reads back with
the mcap reader (every topic, its count and schema), a scan and a pose equal the log and the
trajectory CSV, the truth is the truth CSV; bad input refused like every other output."""

import gzip
import json
import math

import numpy as np
import pytest

pytest.importorskip("mcap")
pytest.importorskip("foxglove_schemas_protobuf")

from conftest import ROOT, assert_user_error, run_cli, shared_file  # noqa: E402

from lfcs.io.recording.foxglove_proto import split_time  # noqa: E402
from lfcs.io.recording.mcap_reader import read_recording, recording_summary  # noqa: E402
from lfcs.io.recording.mcap_writer import TOPICS  # noqa: E402
from lfcs.io.trajectories.trajectory import read_trajectory  # noqa: E402

WALK = ROOT / "maps" / "office-walk.jsonl.gz"
WALK_TRUTH = ROOT / "maps" / "office-walk-truth.csv"
PER_SCAN = ["/tf", "/scan", "/lines", "/matches", "/estimate/covariance", "/estimate",
            "/odometry", "/stats"]
ONCE = ["/map", "/tf_static", "/estimate/path", "/odometry/path"]
INTEL_START = "-0.097248,-0.052526,0.047925"


def _yaw(q):
    return 2 * math.atan2(q.z, q.w)


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    d = tmp_path_factory.mktemp("walk")
    r = run_cli("convert", ROOT / "maps/office.dxf", "--layer-config",
                ROOT / "maps/office-layers.toml", "-o", d / "map.json")
    assert r.code == 0, r
    r = run_cli("run", "--map", d / "map.json", "--log", WALK, "--height", "2.0", "--config",
                ROOT / "maps/pipeline.toml", "--out", d / "walk.csv", "--mcap", d / "walk.mcap",
                "--truth", WALK_TRUTH)
    assert r.code == 0, r
    assert "wrote" in r.out and "walk.mcap" in r.out
    return d


def _check_topics(path, scans, truth=False):
    summary = recording_summary(path)
    per_scan = PER_SCAN + (["/truth"] if truth else [])
    once = ONCE + (["/truth/path"] if truth else [])
    assert sorted(summary) == sorted(per_scan + once)
    for topic, (count, schema) in summary.items():
        assert schema == TOPICS[topic], topic
        assert count == (scans if topic in per_scan else 1), (topic, count)
    return summary


def test_walk_recording_has_every_topic_once_per_scan(walk):
    csv = read_trajectory(walk / "walk.csv")
    _check_topics(walk / "walk.mcap", len(csv["t"]), truth=True)


def test_walk_scan_and_pose_equal_the_log_and_the_csv(walk):
    csv = read_trajectory(walk / "walk.csv")
    k = 200
    t = csv["t"][k]
    ns = round(t * 1e9)
    got = {topic: msg for topic, _, msg in read_recording(walk / "walk.mcap", start_time=ns,
                                                           end_time=ns + 1)}
    est = got["/estimate"].pose
    assert (est.position.x, est.position.y) == (csv["x"][k], csv["y"][k])
    assert _yaw(est.orientation) == pytest.approx(csv["theta"][k], abs=1e-12)
    stats = got["/stats"]
    assert (stats["extracted"], stats["matched"], stats["lost"], stats["status"]) == (
        csv["n_extracted"][k], csv["n_matched"][k], bool(csv["lost"][k]), csv["status"][k])
    assert stats["nis"] == csv["nis"][k]
    # map -> odom -> base_link is the estimate (REP-105)
    (mo, ob) = got["/tf"].transforms
    a, b = _yaw(mo.rotation), _yaw(ob.rotation)
    x = mo.translation.x + math.cos(a) * ob.translation.x - math.sin(a) * ob.translation.y
    assert x == pytest.approx(csv["x"][k], abs=1e-9)
    assert math.remainder(a + b - csv["theta"][k], 2 * math.pi) == pytest.approx(0, abs=1e-9)
    # the scan is the log's (default range gate: beams kept, invalid ones NaN)
    scans = [json.loads(line) for line in gzip.open(WALK, "rt")]
    rec = next(s for s in scans if s["type"] == "scan" and s["t"] == t)
    scan = got["/scan"]
    assert scan.frame_id == "laser" and scan.start_angle == rec["angle_min"]
    ranges = np.array([np.nan if r is None else r for r in rec["ranges"]])
    assert len(scan.ranges) == len(ranges)
    ok = ~np.isnan(np.array(scan.ranges))
    assert ok.sum() > 100
    np.testing.assert_array_equal(np.array(scan.ranges)[ok], ranges[ok])
    # the extracted lines: one segment per line, a 2-sigma band each
    (entity,) = got["/lines"].entities
    assert len(entity.lines[0].points) == 2 * csv["n_extracted"][k]
    assert len(entity.triangles[0].indices) == 6 * 3 * csv["n_extracted"][k]
    # the truth at the scan is the truth CSV's row
    truth = np.loadtxt(WALK_TRUTH, delimiter=",", skiprows=1)
    row = truth[np.argmin(np.abs(truth[:, 0] - t))]
    tp = got["/truth"].pose
    assert (tp.position.x, tp.position.y) == pytest.approx((row[1], row[2]), abs=1e-9)


def test_walk_map_and_paths(walk):
    from lfcs.io.maps.mapjson import read_map

    linemap = read_map(walk / "map.json").at_height(2.0)
    read = list(read_recording(walk / "walk.mcap",
                               topics=["/map", "/estimate/path", "/tf_static", "/scan"]))
    got = {topic: msg for topic, _, msg in read}
    last_scan_ns = max(ns for topic, ns, _ in read if topic == "/scan")
    for topic, ns, msg in read:  # the paths hold the whole run: stamped at its end
        if topic == "/estimate/path":
            assert ns == last_scan_ns
            assert msg.timestamp.seconds * 10**9 + msg.timestamp.nanos == last_scan_ns
    (entity,) = got["/map"].entities
    pts = entity.lines[0].points
    assert len(pts) == 2 * len(linemap) and {p.z for p in pts} == {2.0}
    csv = read_trajectory(walk / "walk.csv")
    path = got["/estimate/path"].poses
    assert len(path) == len(csv["t"])      # under PATH_POSES: every pose
    assert path[-1].position.x == csv["x"][-1]
    (static,) = got["/tf_static"].transforms
    assert (static.parent_frame_id, static.child_frame_id, static.translation.z) == (
        "base_link", "laser", 2.0)


def test_simulate_records_the_localization_with_the_truth(walk, tmp_path):
    args = ["simulate", walk / "map.json", "--height", "2.0", "--seconds", "10", "--seed", "3",
            "--people", "2", "-o", tmp_path / "a.jsonl", "--truth", tmp_path / "a.csv"]
    r = run_cli(*args, "--mcap", tmp_path / "a.mcap")
    assert r.code == 0, r
    plain = [a if a != tmp_path / "a.jsonl" else tmp_path / "b.jsonl" for a in args]
    plain = [a if a != tmp_path / "a.csv" else tmp_path / "b.csv" for a in plain]
    assert run_cli(*plain).code == 0
    # the same log and truth, byte for byte, with and without the recording
    assert (tmp_path / "a.jsonl").read_bytes() == (tmp_path / "b.jsonl").read_bytes()
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    truth = np.loadtxt(tmp_path / "a.csv", delimiter=",", skiprows=1)
    _check_topics(tmp_path / "a.mcap", len(truth), truth=True)
    poses = [(t, m.pose) for topic, t, m in read_recording(tmp_path / "a.mcap", topics=["/truth"])]
    assert len(poses) == len(truth)
    for (t, p), row in zip(poses, truth):
        assert t == round(row[0] * 1e9)
        assert (p.position.x, p.position.y) == (row[1], row[2])
    est = [m.pose.position for _, _, m in read_recording(tmp_path / "a.mcap",
                                                         topics=["/estimate"])]
    err = np.hypot([e.x for e in est] - truth[:, 1], [e.y for e in est] - truth[:, 2])
    assert err.mean() < 0.05           # it localizes


@pytest.mark.realdata
def test_intel_slice_recording(tmp_path):
    log = shared_file("logs/intel.clf.gz")
    corr = shared_file("logs/intel-corrected.clf.gz")
    import sys

    sys.path.insert(0, str(ROOT / "tests"))
    from log_slices import corrected_scans, quick_map

    from lfcs.io.logs.carmen import iter_carmen
    from lfcs.io.maps.mapjson import write_map
    from lfcs.plugins.manager import load_registries
    from lfcs.scans.scan import ScanEvent

    raw = tmp_path / "raw.clf"
    n = 0
    with gzip.open(log, "rt") as src, open(raw, "w") as out:
        for line in src:
            n += line.startswith("FLASER")
            if n > 300:
                break
            out.write(line)
    scans = corrected_scans(corr, 976052857.337 + 120)
    write_map(quick_map(scans, load_registries().extractors.create("split-and-merge")),
              tmp_path / "map.json")
    r = run_cli("run", "--map", tmp_path / "map.json", "--log", raw, f"--initial-pose={INTEL_START}",
                "--out", tmp_path / "t.csv", "--mcap", tmp_path / "t.mcap", "-q")
    assert r.code == 0, r
    csv = read_trajectory(tmp_path / "t.csv")
    assert len(csv["t"]) == 300
    _check_topics(tmp_path / "t.mcap", 300)
    k = 123
    sec, nanos = split_time(csv["t"][k])
    ns = sec * 1_000_000_000 + nanos
    got = {topic: m for topic, _, m in read_recording(tmp_path / "t.mcap", start_time=ns,
                                                      end_time=ns + 1)}
    assert (got["/estimate"].pose.position.x, got["/estimate"].pose.position.y) == (
        csv["x"][k], csv["y"][k])
    ev = [e for e in iter_carmen(raw) if isinstance(e, ScanEvent)][k]
    assert ev.t == csv["t"][k]
    got_r = np.array(got["/scan"].ranges)
    ok = ~np.isnan(got_r)
    assert 0 < ok.sum() <= len(ev.scan.ranges) == len(got_r)
    np.testing.assert_array_equal(got_r[ok], ev.scan.ranges[ok])
    assert got["/stats"]["matched"] == csv["n_matched"][k]


def test_bad_input_is_refused(walk, tmp_path):
    m = walk / "map.json"
    base = ["run", "--map", m, "--log", WALK, "--out", tmp_path / "t.csv"]
    assert_user_error(run_cli(*base, "--mcap", m), "overwrite the input")
    assert_user_error(run_cli(*base, "--mcap", tmp_path / "t.csv"), "also the")
    assert_user_error(run_cli(*base, "--mcap", tmp_path / "no" / "r.mcap"), "r.mcap")
    assert_user_error(run_cli(*base, "--truth", WALK_TRUTH), "--truth", "--mcap")
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x,y,theta\n0,1,2,nan\n")
    assert_user_error(run_cli(*base, "--mcap", tmp_path / "r.mcap", "--truth", bad), "bad.csv")
    bad.write_text("t,x,y\n0,1,2\n")
    assert_user_error(run_cli(*base, "--mcap", tmp_path / "r.mcap", "--truth", bad), "theta")
    sim = ["simulate", m, "--height", "2", "-o", tmp_path / "s.jsonl", "--truth",
           tmp_path / "s.csv"]
    assert_user_error(run_cli(*sim, "--mcap", m), "overwrite the input")
    assert_user_error(run_cli(*sim, "--config", ROOT / "maps/pipeline.toml"), "--mcap")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv"]


def test_missing_extra_is_one_line(walk, tmp_path):
    import subprocess
    import sys

    code = ("import sys; sys.modules['mcap'] = None; sys.argv[0] = 'lfcs'; "
            "from lfcs.cli.main import main; main()")
    proc = subprocess.run([sys.executable, "-c", code, "run", "--map", walk / "map.json",
                           "--log", WALK, "--out", tmp_path / "t.csv", "--mcap",
                           tmp_path / "r.mcap"], capture_output=True, text=True)
    assert proc.returncode == 2, proc
    assert proc.stderr.strip() == ("lfcs: error: --mcap needs the optional extra: "
                                   "pip install 'lfcs[mcap]'")
    assert list(tmp_path.iterdir()) == []
