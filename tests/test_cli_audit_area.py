"""``lfcs audit``: coverage stated, the warning, ``--area FILE.geojson`` and its bad inputs."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import ROOT, assert_user_error, shared_file

from lfcs.io.maps.mapjson import write_map
from lfcs.linemap import LineMap


def _box(x0, y0, x1, y1):
    v = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], float)
    e = np.roll(v, -1, axis=0)
    d = e - v
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    return LineMap.from_faces(v, e, n)


@pytest.fixture
def room(tmp_path):
    path = tmp_path / "room.json"
    write_map(_box(0, 0, 10, 4), path)
    return path


def _area(tmp_path, coordinates, name="a.geojson", kind="Polygon"):
    path = tmp_path / name
    path.write_text(json.dumps({"type": "Feature", "properties": {},
                                "geometry": {"type": kind, "coordinates": coordinates}}))
    return path


def test_whole_room_is_full_coverage(cli, room, tmp_path):
    out = tmp_path / "r.json"
    res = cli("audit", room, "--resolution", "0.5", "--json", out, "-q")
    assert res.code == 0, res
    s = json.loads(out.read_text())["summary"]
    # 0.5 m cells: the outer ring of centres is 0.25 m (the clearance) from a face: 18 x 6
    assert (s["audited_area_m2"], s["envelope_area_m2"], s["coverage"]) == (27.0, 27.0, 1.0)
    assert "warning" not in res.err


def test_area_with_a_hole_audits_exactly_it_and_warns(cli, room, tmp_path):
    ring = [[1, 1], [5, 1], [5, 3], [1, 3], [1, 1]]
    hole = [[2, 1.5], [3, 1.5], [3, 2.5], [2, 2.5], [2, 1.5]]
    area = _area(tmp_path, [ring, hole])
    out = tmp_path / "r.json"
    res = cli("audit", room, "--resolution", "0.5", "--area", area, "--json", out, "--png",
              tmp_path / "h.png", "-q")
    assert res.code == 0, res
    report = json.loads(out.read_text())
    x, y = np.array(report["per_cell"]["x"]), np.array(report["per_cell"]["y"])
    assert ((x > 1) & (x < 5) & (y > 1) & (y < 3)).all()
    assert not ((x > 2) & (x < 3) & (y > 1.5) & (y < 2.5)).any()
    assert report["summary"]["cells"] == 8 * 4 - 2 * 2
    assert report["free_space"] == "polygon"
    assert report["summary"]["coverage"] == pytest.approx(28 / 108)
    assert report["warnings"] and "25.9 %" in report["warnings"][0]
    assert "lfcs audit: warning: only 25.9 %" in res.err
    assert report["summary"]["outside_envelope_m2"] == 0.0 and "outside" not in res.err


def test_area_reaching_out_of_the_building_says_so(cli, room, tmp_path):
    area = _area(tmp_path, [[[8, 1], [12, 1], [12, 3], [8, 3], [8, 1]]])
    out = tmp_path / "r.json"
    res = cli("audit", room, "--resolution", "0.5", "--area", area, "--json", out, "-q")
    assert res.code == 0, res
    s = json.loads(out.read_text())["summary"]
    # rows y 1.25-2.75 (4); columns 8.25-9.25 inside the room, 10.75-11.75 outside it, and
    # 9.75 / 10.25 within the 0.25 m clearance of the wall x = 10: 6 x 4 cells of 0.25 m²
    assert (s["audited_area_m2"], s["outside_envelope_m2"]) == (6.0, 3.0)
    assert "3 m² audited lie outside it" in res.err


def test_bad_area_files_are_one_line_errors(cli, room, tmp_path):
    out = tmp_path / "r.json"
    bad = [("open.geojson", [[[0, 0], [1, 0], [0, 0]]], "Polygon", "at least 4"),
           ("line.geojson", [[0, 0], [1, 1]], "LineString", "not a GeoJSON polygon area"),
           ("bow.geojson", [[[0, 0], [2, 2], [2, 0], [0, 2], [0, 0]]], "Polygon", "not valid"),
           ("far.geojson", [[[0, 0], [1e9, 0], [1e9, 1], [0, 0]]], "Polygon", "from the origin")]
    for name, coords, kind, needle in bad:
        assert_user_error(cli("audit", room, "--area", _area(tmp_path, coords, name, kind),
                              "--json", out), name, needle)
    nan = tmp_path / "nan.geojson"
    nan.write_text('{"type": "Polygon", "coordinates": [[[0, 0], [1, NaN], [1, 1], [0, 0]]]}')
    assert_user_error(cli("audit", room, "--area", nan, "--json", out), "nan.geojson")
    assert_user_error(cli("audit", room, "--area", tmp_path / "none.geojson", "--json", out),
                      "none.geojson", "no such file")
    area = _area(tmp_path, [[[1, 1], [3, 1], [3, 3], [1, 1]]])
    assert_user_error(cli("audit", room, "--area", area, "--json", area), "a.geojson")
    assert not out.exists()


@pytest.mark.realdata
def test_pavilion_podium_is_outdoors_unless_asked_and_a_hand_made_area_only(cli, tmp_path):
    plan = shared_file("dxf/barcelona-pavilion.dxf")
    config = ROOT / "docs" / "audit-layers" / "barcelona-pavilion.toml"
    out = tmp_path / "p.json"
    args = ("audit", plan, "--layer-config", config, "--door-gap", "2.5", "--resolution", "0.5")
    assert cli(*args, "--json", out, "-q").code == 0
    inside = json.loads(out.read_text())
    s = inside["summary"]  # the hall and the office wing; the podium and the pools outdoors
    assert inside["free_space"] == "inside" and 150 < s["audited_area_m2"] < 220
    assert s["outdoor_area_m2"] > 500 and s["coverage"] == 1.0
    assert cli(*args, "--outdoors", "--json", out, "-q").code == 0
    whole = json.loads(out.read_text())["summary"]
    assert whole["audited_area_m2"] >= 600 and whole["coverage"] == 1.0
    area = ROOT / "docs" / "audit-areas" / "barcelona-pavilion-hall.geojson"
    res = cli(*args, "--area", area, "--json", out, "-q")
    assert res.code == 0, res
    report = json.loads(out.read_text())
    x, y = np.array(report["per_cell"]["x"]), np.array(report["per_cell"]["y"])
    assert ((x > 29) & (x < 47) & (y > 4.5) & (y < 12.5)).all()
    assert not ((x > 39) & (x < 42) & (y > 8) & (y < 11)).any()
    assert report["summary"]["coverage"] < 0.8 and "warning" in res.err
