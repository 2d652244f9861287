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
    from lfcs.io.trajectory import read_trajectory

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
    assert not out.exists() and not truth.exists()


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
    from lfcs.io.trajectory import read_trajectory

    est, truth = read_trajectory(tmp_path / "t.csv"), read_trajectory(tmp_path / "w.csv")
    assert np.hypot(est["x"] - truth["x"], est["y"] - truth["y"]).mean() < 0.1
