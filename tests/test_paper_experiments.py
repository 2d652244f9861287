"""lfcs paper experiments: the paper's shapes on a short sweep, JSON keys, executor independence
(--jobs 1, --jobs 2, a 2-worker Dask LocalCluster)."""

import json

import numpy as np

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
            "--table1-scans", "2", "-q"]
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


def test_table4_mean_and_spread_across_seeds():
    from lfcs.paper.experiment_tables import table4

    runs = [{"size": s, "lfcs": f, "seed": k, "x": x, "y": 2 * x, "theta": 0.1, "lost": k}
            for s in (10, 20) for f in (True, False) for k, x in enumerate((0.01, 0.03))]
    t = table4(runs, sizes=(10, 20))
    assert t["lfcs"]["x"] == [0.02, 0.02] and t["not_lfcs"]["y"] == [0.04, 0.04]
    assert t["lfcs"]["std"]["x"] == [0.01, 0.01] and t["lfcs"]["std"]["y"] == [0.02, 0.02]
    assert t["not_lfcs"]["std"]["theta"] == [0.0, 0.0]
    assert t["lfcs"]["seeds"] == [2, 2] and t["lfcs"]["lost_scans"] == [1, 1]
