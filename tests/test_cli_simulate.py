"""lfcs simulate through the CLI: byte-identical per seed, readable by run/evaluate, bad input."""

import numpy as np
import pytest

from conftest import assert_user_error

OFFICE = "maps/office.dxf"


@pytest.fixture(scope="module")
def office_map(tmp_path_factory):
    from conftest import ROOT, run_cli

    d = tmp_path_factory.mktemp("sim")
    out = d / "map.json"
    r = run_cli("convert", ROOT / OFFICE, "--layer-config", ROOT / "maps/office-layers.toml",
                "-o", out)
    assert r.code == 0, r
    return out


def test_same_seed_same_bytes_and_localizes(cli, office_map, tmp_path):
    args = ["simulate", office_map, "--height", "2.0", "--people", "8", "--clutter", "5",
            "--seconds", "15", "--seed", "7"]
    a = cli(*args, "-o", tmp_path / "a.jsonl.gz", "--truth", tmp_path / "a.csv")
    b = cli(*args, "-o", tmp_path / "b.jsonl.gz", "--truth", tmp_path / "b.csv", "-q")
    assert a.code == 0 and b.code == 0, (a, b)
    assert (tmp_path / "a.jsonl.gz").read_bytes() == (tmp_path / "b.jsonl.gz").read_bytes()
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    c = cli(*args[:-1], "8", "-o", tmp_path / "c.jsonl.gz", "--truth", tmp_path / "c.csv")
    assert (tmp_path / "c.jsonl.gz").read_bytes() != (tmp_path / "a.jsonl.gz").read_bytes()
    r = cli("run", "--map", office_map, "--log", tmp_path / "a.jsonl.gz", "--height", "2.0",
            "--out", tmp_path / "t.csv")
    assert r.code == 0, r
    e = cli("evaluate", tmp_path / "t.csv", "--truth", tmp_path / "a.csv", "--json",
            tmp_path / "e.json")
    assert e.code == 0, e
    from lfcs.io.trajectories.trajectory import read_trajectory

    est, truth = read_trajectory(tmp_path / "t.csv"), read_trajectory(tmp_path / "a.csv")
    assert np.array_equal(est["t"], truth["t"])
    err = np.hypot(est["x"] - truth["x"], est["y"] - truth["y"])
    assert err.mean() < 0.05


def test_bad_inputs(cli, office_map, tmp_path):
    out, truth = tmp_path / "o.jsonl", tmp_path / "t.csv"
    assert_user_error(cli("simulate", office_map, "--height", "nan", "-o", out, "--truth", truth),
                      "--height")
    assert_user_error(cli("simulate", office_map, "--height", "1", "-o", office_map, "--truth",
                          truth), "map.json")
    assert_user_error(cli("simulate", office_map, "--height", "1", "--route", "1,2;x,3", "-o",
                          out, "--truth", truth), "--route")
    assert_user_error(cli("simulate", office_map, "--height", "1", "--route", "-50,2", "-o", out,
                          "--truth", truth), "free space")
    assert_user_error(cli("simulate", office_map, "--height", "1", "-o", tmp_path / "o.txt",
                          "--truth", truth), ".jsonl")
    assert_user_error(cli("simulate", office_map, "--height", "1", "--sigma-range", "0", "-o",
                          out, "--truth", truth), "--sigma-range")   # was an internal error
    assert not out.exists() and not truth.exists()


def test_second_laser_same_truth_and_odometry(cli, office_map, tmp_path):
    from lfcs.io.logs.jsonl_log import read_jsonl_log
    from lfcs.scans.scan import OdometryEvent, ScanEvent

    args = ["simulate", office_map, "--height", "2.0", "--people", "6", "--seconds", "6",
            "--seed", "4", "--truth"]
    two = [*args, tmp_path / "t.csv", "-o", tmp_path / "a.jsonl.gz", "--second-height", "0.3",
           "--second-log"]
    r = cli(*two, tmp_path / "b.jsonl.gz")
    again = cli(*two[:-1], "--second-log", tmp_path / "b2.jsonl.gz", "-q")
    alone = cli(*args, tmp_path / "t1.csv", "-o", tmp_path / "one.jsonl.gz", "-q")
    assert r.code == again.code == alone.code == 0, (r, again, alone)
    assert "records to" in r.out and str(tmp_path / "b.jsonl.gz") in r.out
    assert (tmp_path / "b.jsonl.gz").read_bytes() == (tmp_path / "b2.jsonl.gz").read_bytes()
    # the first laser's log and the truth do not change when a second laser is added
    assert (tmp_path / "a.jsonl.gz").read_bytes() == (tmp_path / "one.jsonl.gz").read_bytes()
    assert (tmp_path / "t.csv").read_bytes() == (tmp_path / "t1.csv").read_bytes()
    a, b = (list(read_jsonl_log(tmp_path / n)) for n in ("a.jsonl.gz", "b.jsonl.gz"))
    assert [e.pose for e in a if isinstance(e, OdometryEvent)] == \
        [e.pose for e in b if isinstance(e, OdometryEvent)]
    sa, sb = ([e for e in x if isinstance(e, ScanEvent)] for x in (a, b))
    assert [e.t for e in sa] == [e.t for e in sb] and len(sa) == 25
    # at 0.3 m the laser sees legs and the low furniture: other ranges
    assert not np.allclose(np.nan_to_num(sa[10].scan.ranges), np.nan_to_num(sb[10].scan.ranges))
    run = cli("run", "--map", office_map, "--log", tmp_path / "b.jsonl.gz", "--height", "0.3",
              "--out", tmp_path / "e.csv", "-q")
    assert run.code == 0, run
    from lfcs.io.trajectories.trajectory import read_trajectory

    est, truth = read_trajectory(tmp_path / "e.csv"), read_trajectory(tmp_path / "t.csv")
    assert np.hypot(est["x"] - truth["x"], est["y"] - truth["y"]).mean() < 0.1


def test_second_laser_bad_options(cli, office_map, tmp_path):
    base = ["simulate", office_map, "--height", "2", "--seconds", "2", "-o", tmp_path / "a.jsonl",
            "--truth", tmp_path / "t.csv"]
    assert_user_error(cli(*base, "--second-height", "0.3"), "--second-log")
    assert_user_error(cli(*base, "--second-log", tmp_path / "b.jsonl"), "--second-height")
    assert_user_error(cli(*base, "--second-height", "inf", "--second-log", tmp_path / "b.jsonl"),
                      "--second-height")
    assert_user_error(cli(*base, "--second-height", "0.3", "--second-log", tmp_path / "a.jsonl"),
                      "a.jsonl")
    assert_user_error(cli(*base, "--second-height", "0.3", "--second-log", office_map),
                      "map.json")
    assert_user_error(cli(*base, "--second-height", "0.3", "--second-log", tmp_path / "b.txt"),
                      ".jsonl")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.realdata
def test_crowded_walk_on_a_real_plan(cli, shared, tmp_path):
    from conftest import ROOT

    plan = shared("dxf/ceco-house.dxf")
    m = tmp_path / "house.json"
    r = cli("convert", plan, "--layer-config", ROOT / "docs/audit-layers/ceco-house.toml",
            "-o", m)
    assert r.code == 0, r
    s = cli("simulate", m, "--height", "2.0", "--people", "6", "--seconds", "20", "--seed", "1",
            "-o", tmp_path / "w.jsonl.gz", "--truth", tmp_path / "w.csv")
    assert s.code == 0, s
    r = cli("run", "--map", m, "--log", tmp_path / "w.jsonl.gz", "--height", "2.0", "--out",
            tmp_path / "t.csv")
    assert r.code == 0, r
    from lfcs.io.trajectories.trajectory import read_trajectory

    est, truth = read_trajectory(tmp_path / "t.csv"), read_trajectory(tmp_path / "w.csv")
    assert np.hypot(est["x"] - truth["x"], est["y"] - truth["y"]).mean() < 0.1
