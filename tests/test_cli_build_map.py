"""``lfcs build-map`` and ``lfcs fit-motion`` through the CLI on simulated logs."""

import numpy as np
import pytest

from conftest import assert_user_error, run_cli
from lfcs.simulation import simple as sm
from lfcs.geometry import angle_diff, signed_distance
from lfcs.io.logs.jsonl_log import write_jsonl_log
from lfcs.io.maps.mapjson import read_map
from lfcs.io.trajectories.trajectory import write_trajectory
from lfcs.localization.pipeline import Estimate


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """A room walk: a log whose scans carry the true poses, one with drifting odometry,
    and the truth as a trajectory CSV."""
    d = tmp_path_factory.mktemp("bm")
    rng = np.random.default_rng(7)
    room = sm.room_map()
    path = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6), (2, 6), (2, 3)], step=0.05)
    ev_true, truth = sm.simulate_log(room, path, path, rng=rng, scan_every=4)
    write_jsonl_log(d / "posed.jsonl", ev_true)
    odo = sm.drifting_odometry(path, rng=rng)
    ev_odo, _ = sm.simulate_log(room, path, odo, rng=rng, scan_every=4)
    write_jsonl_log(d / "raw.jsonl", ev_odo)
    stamps = [e.t for e in ev_true if type(e).__name__ == "ScanEvent"]
    write_trajectory(d / "truth.csv", [Estimate(t, *map(float, p), np.eye(3) * 1e-4, 0, 0,
                                                  0.0, False) for t, p in zip(stamps, truth)])
    return d, room


def _faces_found(built, room, tol=0.02, tol_alpha=0.03):
    """How many true faces have a built face of the same orientation through both their
    endpoints (within ``tol`` metres)."""
    found = 0
    for i in range(len(room)):
        same = np.abs(angle_diff(built.alpha, room.alpha[i])) < tol_alpha
        d = np.maximum(np.abs(signed_distance(room.start[i], built.rho, built.alpha)),
                       np.abs(signed_distance(room.end[i], built.rho, built.alpha)))
        found += bool(np.any(same & (d < tol)))
    return found


def test_map_from_the_poses_stored_with_the_scans(logs, tmp_path):
    d, room = logs
    out = tmp_path / "m.json"
    res = run_cli("build-map", d / "posed.jsonl", "-o", out, "--png", tmp_path / "m.png")
    assert res.code == 0, res
    built = read_map(out)
    assert _faces_found(built.select(built.lengths > 5), room, 0.01, 0.003) == 4  # the walls
    assert _faces_found(built, room) >= len(room) - 2   # pillar faces seen at grazing angles
    assert (tmp_path / "m.png").stat().st_size > 1000


def test_map_from_a_trajectory_csv_beats_odometry(logs, tmp_path):
    d, room = logs
    res = run_cli("build-map", d / "raw.jsonl", "--poses", d / "truth.csv", "-o", tmp_path / "a.json")
    assert res.code == 0, res
    posed = read_map(tmp_path / "a.json")
    assert _faces_found(posed.select(posed.lengths > 5), room, 0.01, 0.003) == 4
    res = run_cli("build-map", d / "raw.jsonl", "-o", tmp_path / "b.json")   # drifting odometry
    assert res.code == 0, res
    drift = read_map(tmp_path / "b.json")
    assert _faces_found(drift.select(drift.lengths > 5), room, 0.01, 0.003) < 4


def test_refine_localizes_the_raw_log_and_rebuilds(logs, tmp_path):
    d, room = logs
    res = run_cli("build-map", d / "posed.jsonl", "--refine", "1", "--log", d / "raw.jsonl",
                  "-o", tmp_path / "r.json")
    assert res.code == 0, res
    assert "refine 1: 0 of" in res.err
    refined = read_map(tmp_path / "r.json")
    assert _faces_found(refined.select(refined.lengths > 5), room, 0.03, 0.01) == 4


@pytest.mark.parametrize("case", ["same-output", "refine-without-log", "no-match", "empty",
                                  "nan-option", "nan-poses", "bad-pose-sigma"])
def test_build_map_bad_input(logs, tmp_path, case):
    d, _ = logs
    out = tmp_path / "o.json"
    if case == "same-output":
        res = run_cli("build-map", d / "posed.jsonl", "-o", d / "posed.jsonl")
        assert_user_error(res, "choose another output path")
    elif case == "refine-without-log":
        res = run_cli("build-map", d / "posed.jsonl", "--refine", "2", "-o", out)
        assert_user_error(res, "--log")
    elif case == "no-match":
        res = run_cli("build-map", d / "raw.jsonl", "--poses", d / "truth.csv",
                      "--poses-offset", "1000", "-o", out)
        assert_user_error(res, "no pose matches")
    elif case == "empty":
        (tmp_path / "e.jsonl").write_text("")
        res = run_cli("build-map", tmp_path / "e.jsonl", "-o", out)
        assert_user_error(res, "no scans")
    elif case == "nan-option":
        res = run_cli("build-map", d / "posed.jsonl", "--poses-offset", "nan", "-o", out)
        assert_user_error(res, "--poses-offset", "finite")
    elif case == "nan-poses":
        bad = tmp_path / "bad.csv"
        bad.write_text("t,x,y,theta\n0.0,nan,0,0\n")
        res = run_cli("build-map", d / "raw.jsonl", "--poses", bad, "-o", out)
        assert_user_error(res, "bad.csv", "line 2: x 'nan' is not a finite number")
    else:
        res = run_cli("build-map", d / "posed.jsonl", "--pose-sigma", "-0.1", "0", "-o", out)
        assert_user_error(res, "--pose-sigma")
    assert not out.exists()


def test_fit_motion_is_consistent_on_its_log(logs, tmp_path):
    d, _ = logs
    snippet = tmp_path / "motion.toml"
    res = run_cli("fit-motion", d / "raw.jsonl", "--poses", d / "truth.csv", "-o", snippet)
    assert res.code == 0, res
    line = next(l for l in res.out.splitlines() if l.startswith("mean NEES"))
    after = float(line.split("after (odometry, fitted): ")[1].split(";")[0])
    lo, hi = (float(v) for v in line.split("[")[1].rstrip("]").split(","))
    assert lo <= after <= hi
    # the snippet is a valid pipeline config that lfcs run accepts
    from lfcs.localization.config import load_config
    cfg = load_config(snippet)
    assert cfg.motion.name == "odometry"
    assert cfg.motion.params["scale"] > 0
