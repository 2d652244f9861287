"""``lfcs audit`` through the CLI: outputs, exit codes, bad input, the real plans."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import ROOT, assert_user_error, shared_file

from lfcs.io.maps.mapjson import write_map
from lfcs.linemap import LineMap


def box(x0, y0, x1, y1, inward=True, z=None):
    v = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], float)
    e = np.roll(v, -1, axis=0)
    d = e - v
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    return LineMap.from_faces(v, e, n if inward else -n,
                              z=None if z is None else np.tile(z, (4, 1)))


@pytest.fixture
def corridor_map(tmp_path):
    path = tmp_path / "corridor.json"
    low = box(14, 0.6, 16, 1.4, inward=False, z=[0.0, 0.8])
    write_map(LineMap.concatenate([box(0, 0, 30, 2), low]), path)
    return path


def test_audit_writes_report_zones_and_heatmap(cli, corridor_map, tmp_path):
    out = tmp_path / "r.json"
    res = cli("audit", corridor_map, "--height", "2.0", "--resolution", "0.5", "--max-range", "8",
              "--json", out, "--png", tmp_path / "h.png", "--geojson", tmp_path / "z.geojson")
    assert res.code == 0, res
    report = json.loads(out.read_text())
    s = report["summary"]
    assert s["cells"] > 100 and s["height"] == 2.0
    assert 0 < s["degenerate_fraction"] < 1 and s["blind_fraction"] == 0
    assert (tmp_path / "h.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    zones = json.loads((tmp_path / "z.geojson").read_text())
    assert zones["type"] == "FeatureCollection"
    assert "observable" in res.err


def test_require_observable_sets_the_exit_status(cli, corridor_map, tmp_path):
    args = ("audit", corridor_map, "--resolution", "0.5", "--max-range", "8", "-q",
            "--json", tmp_path / "r.json")
    fail = cli(*args, "--require-observable", "0.9")
    assert fail.code == 1, fail
    assert "below the required 0.9" in fail.err
    ok = cli(*args, "--require-observable", "0.1")
    assert ok.code == 0, ok


def test_compare_heights_picks_the_best(cli, corridor_map, tmp_path):
    out = tmp_path / "r.json"
    res = cli("audit", corridor_map, "--compare-heights", "0.3", "2.0", "--resolution", "0.5",
              "--max-range", "8", "--json", out, "--jobs", "2", "--geojson", tmp_path / "z.geojson",
              "--png", tmp_path / "h.png")
    assert res.code == 0, res
    report = json.loads(out.read_text())
    cmp = report["comparison"]
    assert cmp["best_height"] == 0.3 and report["summary"]["height"] == 0.3
    assert [r["height"] for r in cmp["heights"]] == [0.3, 2.0]
    zones = json.loads((tmp_path / "z.geojson").read_text())
    assert sorted({f["properties"]["height"] for f in zones["features"]}) == [0.3, 2.0]
    # one picture per height, named by it (never the best one under another's name)
    assert (tmp_path / "h.0.3m.png").exists() and (tmp_path / "h.2m.png").exists()
    assert not (tmp_path / "h.png").exists()


def test_narrow_fov_headings(cli, corridor_map, tmp_path):
    out = tmp_path / "r.json"
    res = cli("audit", corridor_map, "--fov", "180", "--headings", "4", "--resolution", "1.0",
              "--json", out, "-q", "--map-covariance")
    assert res.code == 0, res
    report = json.loads(out.read_text())
    assert report["sensor"]["headings"] == 4 and report["sensor"]["fov_deg"] == 180
    assert report["options"]["map_covariance"] is True


def test_bad_inputs_are_one_line_errors(cli, corridor_map, tmp_path):
    out = tmp_path / "r.json"
    assert_user_error(cli("audit", tmp_path / "missing.json", "--json", out), "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert_user_error(cli("audit", bad, "--json", out), "bad.json")
    assert_user_error(cli("audit", corridor_map, "--json", tmp_path / "no" / "r.json"),
                      "does not exist")
    assert_user_error(cli("audit", corridor_map, "--height", "5", "--json", out,
                          "--compare-heights", "1e400"), "finite")
    assert not out.exists()


def test_no_line_at_height_is_an_input_error(cli, tmp_path):
    path = tmp_path / "low.json"
    write_map(box(0, 0, 4, 4, z=[0.0, 1.0]), path)
    assert_user_error(cli("audit", path, "--height", "2", "--json", tmp_path / "r.json"),
                      "no map line exists at height 2 m")


@pytest.mark.realdata
def test_real_plan_audited_at_two_heights(cli, tmp_path):
    plan = shared_file("dxf/hal9k-hackerspace.dxf")
    config = ROOT / "docs" / "audit-layers" / "hal9k-hackerspace.toml"
    out = tmp_path / "hal9k.json"
    res = cli("audit", plan, "--layer-config", config, "--compare-heights", "0.3", "2.0",
              "--resolution", "0.5", "--json", out, "--png", tmp_path / "hal9k.png")
    assert res.code == 0, res
    report = json.loads(out.read_text())
    assert report["summary"]["cells"] > 300
    assert {r["height"] for r in report["comparison"]["heights"]} == {0.3, 2.0}
    assert report["map"]["lines_at_height"] > 50


@pytest.mark.realdata
def test_real_plans_through_reader_and_conversion():
    """All three plans: A's DXF reader + B's conversion + the audit at 0.3 and 2.0 m."""
    from lfcs.audit import SensorModel, audit
    from lfcs.mapping.convert import plan_to_linemap
    from lfcs.mapping.layers import read_layer_config
    from lfcs.mapping.plan import PlanReadOptions
    from lfcs.plugins.manager import load_registries

    readers = load_registries().plan_readers
    for name in ("ceco-house", "barcelona-pavilion", "hal9k-hackerspace"):
        path = shared_file(f"dxf/{name}.dxf")
        config = read_layer_config(ROOT / "docs" / "audit-layers" / f"{name}.toml")
        reader = readers.create(readers.for_suffix(path).name)
        linemap, _ = plan_to_linemap(reader.read(path, PlanReadOptions(layer_config=config)))
        counts = {}
        for h in (0.3, 2.0):
            r = audit(linemap, SensorModel(height=h), resolution=0.5)
            s = r.report()["summary"]
            assert s["cells"] > 50, name
            assert s["observable_fraction"] + s["degenerate_fraction"] + s["blind_fraction"] \
                == pytest.approx(1.0)
            counts[h] = len(r.linemap)
        # furniture and low walls exist only in the low plane (hal9k has no heights)
        assert counts[0.3] >= counts[2.0], name


def test_segments_json_plan_goes_through_reader_and_conversion(cli, tmp_path):
    plan = ROOT / "maps" / "office-segments.json"
    out = tmp_path / "office.json"
    res = cli("audit", plan, "--resolution", "0.5", "--json", out, "-q", "--seed", "2,2")
    assert res.code == 0, res
    report = json.loads(out.read_text())
    assert report["free_space"] == "seeds" and report["summary"]["cells"] > 20


WALLS_ONLY = '[[layer]]\npattern = "walls"\n\n[[layer]]\npattern = "*"\ninclude = false\n'


def test_an_l_building_audits_its_inside_per_room_named_from_its_text(cli, tmp_path):
    from dxf_builders import l_building, new_doc, save

    plan = save(l_building(new_doc()), tmp_path, "l.dxf")
    config = tmp_path / "walls.toml"
    config.write_text(WALLS_ONLY)
    out = tmp_path / "r.json"
    args = ("audit", plan, "--layer-config", config, "--resolution", "0.25", "--clearance", "0")
    res = cli(*args, "--json", out)
    assert res.code == 0, res
    report = json.loads(out.read_text())
    s = report["summary"]
    assert report["free_space"] == "inside"
    # the inside of the walls is 97.44 m2; the disc closing the 1 m entrance bites 0.09 m in
    assert abs(s["audited_area_m2"] - 97.44) < 0.05 * 97.44 and s["coverage"] == 1.0
    # the notch (18 m2 of the convex hull, less its corner sliver and the walls' side) is left out
    assert 15.0 < s["outdoor_area_m2"] <= 18.0 and "m² outdoors left out" in res.err
    x, y = np.array(report["per_cell"]["x"]), np.array(report["per_cell"]["y"])
    def indoors(x, y):  # the rooms and the entrance (x 2-3 through the 0.2 m wall)
        return (((x > 0.2) & (x < 11.8) & (y > 0.2) & (y < 5.8))
                | ((x > 0.2) & (x < 5.8) & (y > 0.2) & (y < 11.8))
                | ((x > 2) & (x < 3) & (y > 0) & (y < 0.2)))

    # no cell outdoors (not even in the sliver a disc leaves in the notch's corner), none in
    # a wall, and so none of the worst cells
    assert indoors(x, y).all()
    worst = np.array([(c["x"], c["y"]) for c in report["worst_cells"]])
    assert len(worst) == 10 and indoors(worst[:, 0], worst[:, 1]).all()
    rooms = {r["name"]: r for r in report["rooms"]}
    assert set(rooms) == {"Office", "Hall"}            # the "40 m2" line names no room
    assert rooms["Office"]["cells"] + rooms["Hall"]["cells"] == s["cells"]
    assert "rooms: " in res.err and "Office" in res.err
    # the outdoor floor on request: the notch bounded on most sides comes back
    assert cli(*args, "--outdoors", "--json", out, "-q").code == 0
    with_notch = json.loads(out.read_text())
    x, y = np.array(with_notch["per_cell"]["x"]), np.array(with_notch["per_cell"]["y"])
    assert with_notch["free_space"] == "envelope" and ((x > 7) & (y > 7)).sum() > 100


def test_strict_units_refuse_a_plan_declared_mm_drawn_in_inches(cli, tmp_path):
    from dxf_builders import l_building, new_doc, save

    plan = save(l_building(new_doc(insunits=4), k=1 / 0.0254, door_swing=True), tmp_path)
    out = tmp_path / "m.json"
    fix = "the drawing is likely in 'in' (3 of 3 measures plausible; use --units in)"
    for args in (["convert", plan, "-o", out], ["validate", plan],
                 ["audit", plan, "--json", out]):
        assert_user_error(cli(*args, "--strict-units"), "plan.dxf: --strict-units", fix)
        assert not out.exists()
    res = cli("convert", plan, "-o", out, "-q")  # without: a warning
    assert res.code == 0 and fix in res.err
    assert cli("convert", plan, "-o", out, "--units", "in", "--strict-units", "-q").code == 0
