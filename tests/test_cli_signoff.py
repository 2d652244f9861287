"""lfcs signoff through the CLI: the table, JSON = schema model, CSV, executor independence
(--jobs 1, --jobs 2, a Dask LocalCluster), bad input, a real plan."""

import csv
import json

import pytest

from conftest import assert_user_error
from lfcs.io.results.signoff_json import SignoffReport


@pytest.fixture(scope="module")
def office_map(tmp_path_factory):
    from conftest import ROOT, run_cli

    out = tmp_path_factory.mktemp("signoff") / "map.json"
    r = run_cli("convert", ROOT / "maps/office.dxf", "--layer-config",
                ROOT / "maps/office-layers.toml", "-o", out)
    assert r.code == 0, r
    return out


ARGS = ["--heights", "2.0,0.3", "--people", "6,0", "--seconds", "4", "--runs", "2",
        "--clutter", "4"]


def test_table_json_csv_and_executors(cli, office_map, tmp_path, dask_scheduler):
    one = cli("signoff", office_map, *ARGS, "--json", tmp_path / "a.json", "--csv",
              tmp_path / "a.csv")
    two = cli("signoff", office_map, *ARGS, "--json", tmp_path / "b.json", "--jobs", "2", "-q")
    dask = cli("signoff", office_map, *ARGS, "--json", tmp_path / "c.json", "--scheduler",
               dask_scheduler, "-q")
    assert one.code == two.code == dask.code == 0, (one, two, dask)
    docs = [json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json", "c.json")]
    from lfcs import __version__

    assert docs[0]["command"] == ["lfcs", "signoff", str(office_map), *ARGS, "--json",
                                  str(tmp_path / "a.json"), "--csv", str(tmp_path / "a.csv")]
    assert docs[1]["command"][-4:] == [str(tmp_path / "b.json"), "--jobs", "2", "-q"]
    assert docs[0]["version"] == 2 and docs[0]["lfcs_version"] == __version__
    for doc in docs:
        del doc["command"]
    assert docs[0] == docs[1] == docs[2]  # the executor changes nothing but the command
    report = SignoffReport.model_validate(docs[0])
    assert [(r.height_m, r.people) for r in report.rows] == [(0.3, 0), (0.3, 6), (2.0, 0),
                                                             (2.0, 6)]
    assert all(r.runs == 2 and r.scans == 34 for r in report.rows)
    by = {(r.height_m, r.people): r for r in report.rows}
    # nobody is taller than 1.95 m: the laser at 2 m does not see the crowd at all
    assert by[2.0, 0].model_dump(exclude={"people", "people_per_100m2"}) == \
        by[2.0, 6].model_dump(exclude={"people", "people_per_100m2"})
    assert by[0.3, 0].mean_heading_deg != by[0.3, 6].mean_heading_deg  # legs seen at 0.3 m
    assert all(r.mean_position_m < 0.05 and r.off_s == 0 for r in report.rows)
    assert "best height in the densest crowd" in one.out and "mean pos m" in one.out
    rows = list(csv.DictReader((tmp_path / "a.csv").open()))
    assert [float(r["mean_position_m"]) for r in rows] == [r.mean_position_m for r in report.rows]
    # a height's rows do not depend on the other heights asked for (noise keyed by height)
    alone = cli("signoff", office_map, *ARGS[2:], "--heights", "2", "--json",
                tmp_path / "d.json", "-q")
    assert alone.code == 0, alone
    rows2 = SignoffReport.model_validate_json((tmp_path / "d.json").read_text()).rows
    assert rows2 == [by[2.0, 0], by[2.0, 6]]


def test_bad_inputs(office_map, tmp_path, monkeypatch):
    from lfcs.testing.contract import check_contract

    monkeypatch.setenv("LFCS_SCHEDULER_TIMEOUT", "0.5")
    out, csv_out = tmp_path / "s.json", tmp_path / "s.csv"
    cut = tmp_path / "cut.json"
    cut.write_bytes(office_map.read_bytes()[:2000])
    base = ["signoff", office_map, "--seconds", "2", "--runs", "1", "--json"]
    cases = [([*base, out, "--heights", "nan"], "--heights"),
             ([*base, out, "--heights", "0.3,,2"], "--heights"),
             ([*base, out, "--heights", "60"], "no map line exists at height 60 m"),
             ([*base, out, "--people", "3,-1"], "--people"),
             ([*base, out, "--people", "1e9"], "--people"),
             ([*base, office_map], "map.json"),
             ([*base, out, "--csv", office_map], "map.json"),
             ([*base, out, "--csv", out], "s.json"),
             ([*base, tmp_path / "no" / "s.json"], "no"),
             ([*base, out, "--jobs", "2", "--scheduler", "tcp://h:1"], "not both"),
             ([*base, out, "--scheduler", "tcp://127.0.0.1:9"],
              "cannot reach the Dask scheduler within 0.5 s"),
             ([*base, out, "--seconds", "1e6", "--runs", "1000"], "LFCS_MAX_SIM_SCANS"),
             (["signoff", tmp_path / "missing.json", "--json", out], "missing.json"),
             (["signoff", cut, "--json", out], "cut.json")]
    for args, needle in cases:
        res = check_contract(args, [office_map, cut], [out, csv_out], expect=2)
        assert needle in res.err, (args, res)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.json"]


@pytest.mark.realdata
def test_signoff_on_a_real_plan(cli, shared, tmp_path):
    from conftest import ROOT

    plan = shared("dxf/ceco-house.dxf")
    r = cli("signoff", plan, "--layer-config", ROOT / "docs/audit-layers/ceco-house.toml",
            "--heights", "0.3,2.0", "--people", "20", "--seconds", "8", "--runs", "1",
            "--json", tmp_path / "s.json", "-q")
    assert r.code == 0, r
    report = SignoffReport.model_validate_json((tmp_path / "s.json").read_text())
    assert len(report.rows) == 2 and all(row.scans == 33 for row in report.rows)
    assert all(row.mean_position_m < 0.1 and row.lost_s == 0 for row in report.rows)
