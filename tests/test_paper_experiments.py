"""lfcs paper experiments: the paper's shapes on a short sweep, JSON keys, executor independence
(--jobs 1, --jobs 2, a 2-worker Dask LocalCluster)."""

import json

import numpy as np
import pytest

from lfcs.facade import localize
from lfcs.paper.experiments import still_features, table1_task, table4_task


def test_table4_lfcs_sees_few_long_lines_and_localizes():
    a = table4_task(20, True, 3, 15.0, localize)
    b = table4_task(20, False, 3, 15.0, localize)
    assert 2.0 <= a["matched"] <= 3.5                 # the paper: 2-3 in the LFCS
    assert b["matched"] > 3 * a["matched"]            # many more below it
    assert a["lost"] == 0 and a["x"] < 0.05 and a["y"] < 0.05


def test_table1_room_top_view_is_smoother():
    r = table1_task("room", 1, 8)
    assert np.nanmean(r["top_bottom"]) < 1.0 and np.nanmean(r["top_mid"]) < 1.0


def test_cli_json_and_executors_do_not_change_results(cli, tmp_path, dask_scheduler):
    args = ["paper", "experiments", "--runs", "1", "--seconds", "4", "--fig8-seconds", "2",
            "--table1-scans", "2", "--table1-grid", "1,5/0,8", "-q"]
    one = cli(*args, "--json", tmp_path / "a.json", "--png", tmp_path / "figs")
    two = cli(*args, "--jobs", "2", "--json", tmp_path / "b.json")
    dask = cli(*args, "--scheduler", dask_scheduler, "--json", tmp_path / "c.json")
    assert one.code == 0 and two.code == 0 and dask.code == 0, (one, two, dask)
    a, b, c = (json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json", "c.json"))
    assert a == b == c
    assert a["table4"]["sizes_m"] == [10, 20, 40, 80]
    assert set(a["table4"]) >= {"lfcs", "not_lfcs", "paper"}
    assert set(a["table1"]["rooms"]) >= {"top_bottom", "top_mid", "mid_bottom"}
    assert set(a["features_per_scan"]) >= {"lfcs", "not_lfcs"}
    assert (tmp_path / "figs" / "fig8.png").stat().st_size > 1000
    assert (tmp_path / "figs" / "table1-band.png").stat().st_size > 1000
    band = a["table1_band"]
    assert band["people_per_100m2"] == [1.0, 5.0] and len(band["cells"]) == 4
    assert (tmp_path / "figs" / "features-band.png").stat().st_size > 1000
    fb = a["features_band"]
    assert len(fb["cells"]) == 4 and fb["paper"] == {"top": [2, 3], "bottom": [18, 19]}
    assert all(c[v]["matched"]["seeds"] == 1 for c in fb["cells"] for v in ("top", "bottom"))
    cf = a["corridor_fixtures"]
    assert [c["fixtures"] for c in cf["cells"]] == ["none", "door_frames", "signs", "doorways",
                                                    "all"] * 2
    assert a["setup"]["corridor_fixtures_per_10m"] == {"door_frames": 2.0, "signs": 3.0,
                                                       "doorways": 1.0}
    # the bare corridor at 5 people is Table 1's corridor: the same runs, not simulated twice
    bare5 = next(c for c in cf["cells"] if c["people_per_100m2"] == 5 and c["fixtures"] == "none")
    assert bare5["vs_none"]["top_bottom"]["mean"] == 0.0
    assert all(r["reach_s"] is None or r["reach_s"] >= 0 for r in a["fig8"]["lfcs"]["runs"])


def test_cli_table1_grid_bad_values(cli, tmp_path):
    for bad in ("1,5", "1,nan/0", "1,-2/0", "/0"):
        r = cli("paper", "experiments", "--table1-grid", bad, "--json", tmp_path / "x.json")
        assert r.code == 2 and "--table1-grid" in r.out + r.err, (bad, r)
    for opt, bad in (("--corridor-signs", "nan"), ("--corridor-doorways", "-1"),
                     ("--corridor-door-frames", "11")):
        r = cli("paper", "experiments", opt, bad, "--json", tmp_path / "x.json")
        assert r.code == 2 and opt in r.out + r.err and "Traceback" not in r.err, (opt, r)
    assert not (tmp_path / "x.json").exists()


def test_cli_corridor_fixtures_printed_and_chosen(cli, tmp_path):
    out = tmp_path / "c.json"
    r = cli("paper", "experiments", "--runs", "1", "--seconds", "2", "--fig8-seconds", "2",
            "--table1-scans", "2", "--table1-grid", "5/8", "--corridor-door-frames", "0",
            "--corridor-doorways", "0", "--json", out)
    assert r.code == 0, r
    cf = json.loads(out.read_text())["corridor_fixtures"]
    assert [c["fixtures"] for c in cf["cells"]] == ["none", "signs"]
    assert cf["fixture_sets"] == {"none": {}, "signs": {"signs": 3.0}}
    assert "with and without fixtures" in r.out and "signs" in r.out
    assert "Lines matched per scan in the Table 1 rooms" in r.out


def test_table4_mean_and_spread_across_seeds():
    from lfcs.paper.experiment_tables import table4

    runs = [{"size": s, "lfcs": f, "seed": k, "x": x, "y": 2 * x, "theta": 0.1, "lost": k}
            for s in (10, 20) for f in (True, False) for k, x in enumerate((0.01, 0.03))]
    t = table4(runs, sizes=(10, 20))
    assert t["lfcs"]["x"] == [0.02, 0.02] and t["not_lfcs"]["y"] == [0.04, 0.04]
    assert t["lfcs"]["std"]["x"] == [0.01, 0.01] and t["lfcs"]["std"]["y"] == [0.02, 0.02]
    assert t["not_lfcs"]["std"]["theta"] == [0.0, 0.0]
    assert t["lfcs"]["seeds"] == [2, 2] and t["lfcs"]["lost_scans"] == [1, 1]


def test_fig8_per_run_and_never():
    from lfcs.paper.experiment_tables import fig8

    def run(seed, flag, xy):
        return {"seed": seed, "lfcs": flag, "lost": 0,
                "errors": [[x, 0.0, 0.001] for x in xy]}
    runs = [run(1, True, [0.3, 0.005, 0.001]), run(2, True, [0.3, 0.2, 0.1]),
            run(3, False, [0.3, 0.005, 0.02]), run(4, False, [0.3, 0.3, 0.002])]
    f = fig8(runs, rate=2.0)
    lf, nl = f["lfcs"], f["not_lfcs"]
    assert [r["reach_s"] for r in lf["runs"]] == [0.5, None]
    assert lf["reach_s"] == {"mean": 0.5, "std": 0.0, "count": 1, "never": 1}
    assert [r["stay_s"] for r in nl["runs"]] == [None, 1.0] and nl["climbs_back"] == 1
    assert nl["max_after_reach_m"]["mean"] == pytest.approx(0.011)
    assert lf["runs"][0]["start_m"] == 0.3 and len(lf["runs"][1]["xy_m"]) == 3


def test_table1_band_t_interval_over_seeds():
    from scipy.stats import t as student_t

    from lfcs.paper.experiment_tables import table1_band

    def res(p, c, v):
        return {"kind": "room", "people_per_100m2": p, "clutter_per_100m2": c,
                "top_bottom": [v, v, np.nan], "top_mid": [v], "mid_bottom": [v]}
    runs = [res(1, 0, v) for v in (0.4, 0.6)] + [res(5, 0, 0.3)]
    band = table1_band(runs, [1, 5], [0])
    a, b = band["cells"]
    half = student_t.ppf(0.975, 1) * np.std([0.4, 0.6], ddof=1) / np.sqrt(2)
    assert a["top_bottom"]["mean"] == 0.5 and a["top_bottom"]["seeds"] == 2
    assert a["top_bottom"]["low"] == pytest.approx(0.5 - half, abs=1e-5)
    assert b["top_mid"] == {"mean": 0.3, "seeds": 1, "low": None, "high": None}
    assert "Student-t" in band["interval"]


def test_table1_task_crowd_lowers_the_top_view_ratio():
    empty = table1_task("room", 4, 4, people_per_100m2=0.0, clutter_per_100m2=0.0)
    crowd = table1_task("room", 4, 4, people_per_100m2=15.0, clutter_per_100m2=16.0)
    assert crowd["people_per_100m2"] == 15.0 and crowd["clutter_per_100m2"] == 16.0
    assert np.nanmean(crowd["top_bottom"]) < np.nanmean(empty["top_bottom"])


@pytest.mark.realdata
def test_cli_people_check_real_vs_simulated(cli, tmp_path, shared):
    scans = shared("scans/leg-tracker-people.scans.txt.gz")
    out = tmp_path / "p.json"
    r = cli("paper", "experiments", "--runs", "1", "--seconds", "2", "--fig8-seconds", "2",
            "--table1-scans", "1", "--table1-grid", "1/0", "--people-scans", scans,
            "--json", out)
    assert r.code == 0, r
    pc = json.loads(out.read_text())["people_check"]
    assert pc["simulation"]["beams"] == 512 and pc["real"]["beams"] == 512
    assert set(pc["inside_real_p10_p90"]) >= {"leg_width_m", "u_time_variance"}
    assert "leg_spacing_m" in r.out and "inside the real band" in r.out
    same = cli("paper", "experiments", "--people-scans", scans, "--json", scans)
    assert same.code == 2 and "Traceback" not in same.err


def test_table1_corridor_zero_fixtures_equal_the_plain_corridor():
    plain = table1_task("corridor", 9001, 3)
    zero = table1_task("corridor", 9001, 3, fixtures={"door_frames": 0.0, "signs": 0.0,
                                                      "doorways": 0.0})
    for name in ("top_bottom", "top_mid", "mid_bottom"):
        np.testing.assert_array_equal(zero[name], plain[name])


@pytest.mark.parametrize("seed", [9000, 9002])
def test_signs_change_the_top_view_only(seed):
    # signs hang at 1.9-2.4 m: above the people (no obstacle), seen only at 2.0 m
    bare = table1_task("corridor", seed, 4, people_per_100m2=1.0, localize=localize)
    signs = table1_task("corridor", seed, 4, people_per_100m2=1.0, fixtures={"signs": 5.0},
                        localize=localize)
    np.testing.assert_array_equal(signs["mid_bottom"], bare["mid_bottom"])
    assert signs["features"]["bottom"] == bare["features"]["bottom"]
    assert signs["features"]["top"]["extracted"] >= bare["features"]["top"]["extracted"]
    assert signs["fixtures"] == {"signs": 5.0} and bare["fixtures"] == {}


def test_still_features_known_answer_in_a_bare_room():
    # a still laser at the centre of a 10 m square room of walls, looking along +x with a
    # 180 deg field: three walls in view (ahead and both sides), all matched
    from lfcs.simulation.paper_rooms import paper_corridor
    from lfcs.simulation.robot import LaserSpec, laser_scan
    from lfcs.simulation.world import make_world

    world = make_world(paper_corridor(10.0, 10.0))
    pose, rng = np.array([5.0, 5.0, 0.0]), np.random.default_rng(0)
    scans = [laser_scan(world, None, pose, LaserSpec(height=2.0), rng, k * 0.25) for k in range(4)]
    f = still_features(world.linemap.at_height(2.0), scans, pose, localize)
    assert f == {"extracted": 3.0, "matched": 3.0, "scans": 4, "lost": 0}


def test_features_band_and_corridor_fixtures_aggregate_per_seed():
    from lfcs.paper.experiment_tables import corridor_fixtures, features_band

    def feats(top, bottom):
        return {"top": {"extracted": top + 1, "matched": top},
                "bottom": {"extracted": bottom + 1, "matched": bottom}}
    rooms = [{"kind": "room", "seed": s, "people_per_100m2": 1.0, "clutter_per_100m2": 0.0,
              "features": feats(t, b)} for s, t, b in ((1, 2.0, 18.0), (2, 3.0, 19.0))]
    fb = features_band(rooms, [1.0], [0.0])
    cell = fb["cells"][0]
    assert cell["top"]["matched"]["mean"] == 2.5 and cell["bottom"]["extracted"]["mean"] == 19.5
    assert cell["top"]["matched"]["seeds"] == 2 and cell["top"]["matched"]["low"] < 2.5

    def corr(seed, fx, v):
        return {"kind": "corridor", "seed": seed, "people_per_100m2": 5.0, "fixtures": fx,
                "top_bottom": [v, v], "top_mid": [v], "mid_bottom": [1.0]}
    runs = [corr(1, {}, 0.5), corr(2, {}, 0.7), corr(1, {"signs": 3.0}, 0.6),
            corr(2, {"signs": 3.0}, 0.8)]
    cf = corridor_fixtures(runs, [5.0], {"none": {}, "signs": {"signs": 3.0}})
    none, signs = cf["cells"]
    assert none["top_bottom"]["mean"] == 0.6 and signs["top_bottom"]["mean"] == 0.7
    d = signs["vs_none"]["top_bottom"]                  # paired: +0.1 in both seeds
    assert d["mean"] == 0.1 and d["low"] == pytest.approx(0.1) and d["high"] == pytest.approx(0.1)
    assert none["vs_none"]["top_bottom"]["mean"] == 0.0 and none["features"] == {}


def test_the_sweep_runs_a_shared_task_once():
    from lfcs.cli.paper_experiments import _run_once

    calls = []

    def job(x):
        calls.append(x)
        return x * 10
    todo = {"a": [(("k", 1), (job, (1,))), (("k", 2), (job, (2,)))],
            "b": [(("k", 2), (job, (2,)))]}
    assert _run_once(todo, 1, None) == {"a": [10, 20], "b": [20]}
    assert calls == [1, 2]


def test_nobody_in_a_bare_corridor_reads_upsilon_one():
    # the same two walls at every height: the views differ by sensor noise only
    r = table1_task("corridor", 9003, 6, people_per_100m2=0.0)
    for name in ("top_bottom", "top_mid", "mid_bottom"):
        assert abs(np.nanmean(r[name]) - 1.0) < 0.05, name
