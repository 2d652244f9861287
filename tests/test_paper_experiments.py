"""lfcs paper experiments: the paper's shapes on a short sweep, JSON keys, executor independence
(--jobs 1, --jobs 2, a 2-worker Dask LocalCluster)."""

import json

import numpy as np
import pytest

from lfcs.facade import localize
from lfcs.paper.experiments import table1_task, table4_task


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
    assert all(r["reach_s"] is None or r["reach_s"] >= 0 for r in a["fig8"]["lfcs"]["runs"])


def test_cli_table1_grid_bad_values(cli, tmp_path):
    for bad in ("1,5", "1,nan/0", "1,-2/0", "/0"):
        r = cli("paper", "experiments", "--table1-grid", bad, "--json", tmp_path / "x.json")
        assert r.code == 2 and "--table1-grid" in r.out + r.err, (bad, r)
    assert not (tmp_path / "x.json").exists()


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
