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


@pytest.fixture(scope="module")
def paired(tmp_path_factory, logs):
    """The posed log's scans on a clock 1000 s later, a raw log whose odometry jumps 1 m
    sideways and turns 0.8 rad halfway (a kidnapped robot), and one whose odometry turns
    0.2 rad per metre driven."""
    import dataclasses

    from lfcs.io.logs.jsonl_log import read_jsonl_log
    from lfcs.scans.scan import ScanEvent

    d, room = logs
    events = list(read_jsonl_log(d / "posed.jsonl"))
    later = [dataclasses.replace(e, t=e.t + 1000.0) for e in events]
    write_jsonl_log(d / "later.jsonl", later)
    path = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6), (2, 6), (2, 3)], step=0.05)
    odo = path.copy()
    odo[len(odo) // 2:, 1:] += (1.0, 0.8)
    ev, _ = sm.simulate_log(room, path, odo, rng=np.random.default_rng(8), scan_every=4)
    write_jsonl_log(d / "kidnapped.jsonl", ev)
    odo = sm.drifting_odometry(path, rng=np.random.default_rng(3), heading_drift=0.2)
    ev, _ = sm.simulate_log(room, path, odo, rng=np.random.default_rng(9), scan_every=4)
    write_jsonl_log(d / "turning.jsonl", ev)
    return d, room, sum(isinstance(e, ScanEvent) for e in events)


@pytest.mark.slow
def test_coverage_is_printed_and_kept_in_the_meta(paired, tmp_path):
    d, _, _ = paired
    res = run_cli("build-map", d / "posed.jsonl", "-o", tmp_path / "m.json")
    assert res.code == 0, res
    cov = read_map(tmp_path / "m.json").meta["coverage"]
    assert cov["points"] > 0.9 and cov["scan_median"] > 0.9 and cov["n_sigma"] == 3.0
    assert f"coverage: {100 * cov['points']:.1f} % of {cov['n_points']} scan points" in res.out
    assert "warning" not in res.err
    # the scans placed with odometry turning 0.2 rad/m: few faces, and build-map says so
    res = run_cli("build-map", d / "turning.jsonl", "-o", tmp_path / "s.json")
    assert res.code == 0, res
    low = read_map(tmp_path / "s.json").meta["coverage"]["points"]
    assert low < 0.6
    assert f"lfcs: warning: only {100 * low:.1f} % of the scan points lie on the map" in res.err


@pytest.mark.slow
def test_a_log_on_another_clock_pairs_by_identical_ranges(paired, tmp_path):
    d, room, n = paired
    res = run_cli("build-map", d / "later.jsonl", "--poses", d / "posed.jsonl",
                  "-o", tmp_path / "m.json")
    assert res.code == 0, res
    assert f"poses: {n} of {n} scans paired with posed.jsonl by identical ranges" in res.out
    built = read_map(tmp_path / "m.json")
    assert _faces_found(built.select(built.lengths > 5), room, 0.01, 0.003) == 4
    res = run_cli("build-map", d / "later.jsonl", "--poses", d / "posed.jsonl",
                  "--match", "time", "-o", tmp_path / "t.json")
    assert_user_error(res, "no pose matches")


@pytest.mark.slow
def test_refine_stops_and_keeps_the_map_when_the_track_is_lost(paired, tmp_path):
    d, _, _ = paired
    res = run_cli("build-map", d / "posed.jsonl", "-o", tmp_path / "first.json")
    assert res.code == 0, res
    res = run_cli("build-map", d / "posed.jsonl", "--refine", "2", "--log", d / "kidnapped.jsonl",
                  "-o", tmp_path / "r.json")
    assert res.code == 0, res
    assert "refine 1:" in res.err and "refine 2:" not in res.err
    assert "(> 5 %, --max-lost): stopped, kept the map of LOG's poses" in res.err
    assert read_map(tmp_path / "r.json").equals(read_map(tmp_path / "first.json"))


def test_poses_from_a_trajectory_csv_skip_its_unconfirmed_and_lost_rows(logs, tmp_path):
    """A --global run's rows before confirmation (the odometry's guess) never place scans."""
    d, _ = logs
    from lfcs.io.trajectories.trajectory import read_trajectory

    tr = read_trajectory(d / "truth.csv")
    rows = [Estimate(t, x, y, th, np.eye(3) * 1e-4, 0, 0, 0.0, False)
            for t, x, y, th in zip(tr["t"], tr["x"], tr["y"], tr["theta"])]
    n = len(rows)
    bad = [r._replace(x=r.x + 3.0, theta=r.theta + 0.5, lost=True, confirmed=k < n // 3)
           if k < n // 3 or n // 2 <= k < n // 2 + 20 else r for k, r in enumerate(rows)]
    write_trajectory(tmp_path / "global.csv", bad)
    write_trajectory(tmp_path / "kept.csv", [r for r, b in zip(rows, bad) if not b.lost])
    assert {"unconfirmed", "lost"} <= set(read_trajectory(tmp_path / "global.csv")["status"])
    for name in ("global", "kept"):
        res = run_cli("build-map", d / "raw.jsonl", "--poses", tmp_path / f"{name}.csv", "-o",
                      tmp_path / f"{name}.json")
        assert res.code == 0, res
    a, b = read_map(tmp_path / "global.json"), read_map(tmp_path / "kept.json")
    assert len(a) == len(b) > 0
    np.testing.assert_array_equal(a.start, b.start)
