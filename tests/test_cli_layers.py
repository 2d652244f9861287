"""``lfcs layers``: the sample plan with known answers, the shared real plans, bad input."""

import json

import numpy as np
import pytest

from conftest import ROOT, assert_user_error, run_cli
from test_maps_generate import load_generator

L_OFFICE = ROOT / "maps" / "l-office.dxf"


@pytest.fixture(scope="module")
def gen():
    return load_generator()


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """``lfcs layers l-office.dxf --json --write-config``: (result, JSON, config path)."""
    tmp = tmp_path_factory.mktemp("layers")
    doc, config = tmp / "layers.json", tmp / "layers.toml"
    result = run_cli("layers", L_OFFICE, "--json", doc, "--write-config", config)
    return result, json.loads(doc.read_text()), config


def test_every_role_of_the_sample_is_named(written, gen):
    result, doc, _ = written
    assert result.code == 0, result
    assert {row["name"]: row["role"] for row in doc["layers"]} == gen.L_LAYERS
    assert set(gen.L_LAYERS.values()) == {"walls", "doors", "windows", "glass", "furniture",
                                          "annotation"}
    assert (doc["units"], doc["units_source"], doc["scale"]) == ("mm", "$INSUNITS", 0.001)
    for row in doc["layers"]:
        assert f"{row['name']}: {row['role']}" in result.out


def test_counts_lengths_and_extents_are_the_known_ones(written, gen):
    rows = {row["name"]: row for row in written[1]["layers"]}
    doors = rows[gen.L_DOOR]
    assert doors["entities"] == {"INSERT": 5} and doors["blocks"] == {"DOOR-900": 5}
    assert doors["door_symbols"] == 5
    arc = np.pi / 2 * gen.L_DOOR_WIDTH                      # each swing, flattened (chords)
    leaf = 2 * (gen.L_DOOR_WIDTH + 0.04)
    assert doors["length_m"] == pytest.approx(5 * (arc + leaf), rel=5e-3)
    furniture = rows[gen.L_FURN]
    assert furniture["blocks"] == {"DESK-1600": 6, "TABLE-3000": 1}
    assert rows[gen.L_TEXT]["entities"] == {"TEXT": len(gen.L_ROOMS)}
    assert rows[gen.L_TEXT]["length_m"] == 0.0
    windows = rows[gen.L_WIN]
    assert windows["entities"] == {"LINE": 2 * len(gen.L_WINDOWS)}
    assert windows["length_m"] == pytest.approx(2 * 1.5 * len(gen.L_WINDOWS))
    walls = rows[gen.L_EXT]
    assert walls["extent_m"] == pytest.approx([30.0, 20.0])
    total = rows[gen.L_EXT]["length_m"] + rows[gen.L_INT]["length_m"]
    assert total == pytest.approx(gen.l_wall_length(), rel=0.02)  # butt ends drawn twice


def test_the_json_follows_its_schema(written):
    from lfcs.io.results.layers_json import LayersReport

    doc = written[1]
    LayersReport.model_validate(doc)
    assert doc["$schema"] == "urn:lfcs:schema:lfcs-plan-layers.v1"


def _faces_at(tmp_path, *args, height=2.0):
    from lfcs.io.maps.mapjson import read_map

    out = tmp_path / "map.json"
    result = run_cli("convert", L_OFFICE, "-o", out, "-q", *args)
    assert result.code == 0, result
    return read_map(out).at_height(height)


def test_with_the_config_it_writes_the_faces_at_2m_are_the_walls(written, gen, tmp_path):
    """No door symbol or desk is a face at 2 m; the opaque faces are the walls (+-5 %)."""
    at2 = _faces_at(tmp_path, "--layer-config", written[2])
    length = np.hypot(*(at2.end - at2.start).T)
    opaque = ~at2.transparent
    assert set(at2.layer[opaque].tolist()) == {gen.L_EXT, gen.L_INT}
    assert set(at2.layer[~opaque].tolist()) == {gen.L_WIN, gen.L_GLASS}
    assert length[opaque].sum() == pytest.approx(gen.l_wall_length(), rel=0.05)
    maps_md = " ".join((ROOT / "docs" / "maps.md").read_text().split())
    assert (f"({length[opaque].sum():.1f} m of faces for {gen.l_wall_length():.1f} m of wall "
            f"outline") in maps_md
    for hinge, end, _, _ in gen.L_DOORS:          # the doorway is open: no face crosses it
        mid = (np.asarray(hinge) + np.asarray(end)) / 2
        assert _distance(at2, mid).min() > 0.4


def _distance(linemap, point):
    a, b = linemap.start, linemap.end
    d = b - a
    t = np.clip(np.sum((point - a) * d, 1) / np.maximum(np.sum(d * d, 1), 1e-12), 0, 1)
    return np.hypot(*(a + t[:, None] * d - point).T)


def test_doors_closed_shuts_every_doorway(written, gen, tmp_path):
    at2 = _faces_at(tmp_path, "--layer-config", written[2], "--doors", "closed")
    doors = at2.layer == gen.L_DOOR
    assert doors.sum() == 2 * len(gen.L_DOORS)                  # each leaf seen from both sides
    for hinge, end, _, _ in gen.L_DOORS:
        mid = (np.asarray(hinge) + np.asarray(end)) / 2
        assert _distance(at2.select(doors), mid).min() < 1e-6
    assert _faces_at(tmp_path, "--layer-config", written[2], "--doors", "closed",
                     height=2.5).layer.tolist().count(gen.L_DOOR) == 0   # doors are 2.1 m


def test_without_a_config_door_blocks_are_still_openings(gen, tmp_path):
    at2 = _faces_at(tmp_path)
    assert gen.L_DOOR not in set(at2.layer.tolist())


def test_the_written_config_is_valid_and_commented(written):
    from lfcs.mapping.layers import read_layer_config

    config = read_layer_config(written[2])
    text = written[2].read_text()
    assert "written by `lfcs layers --write-config`" in text
    assert [r.role for r in config.rules] == [row["role"] for row in written[1]["layers"]]


def test_outputs_are_refused_when_they_are_the_input(tmp_path):
    plan = tmp_path / "plan.dxf"
    plan.write_bytes(L_OFFICE.read_bytes())
    assert_user_error(run_cli("layers", plan, "--json", plan), "plan.dxf")
    assert plan.read_bytes() == L_OFFICE.read_bytes()
    assert_user_error(run_cli("layers", tmp_path / "missing.dxf"), "missing.dxf")
    bad = tmp_path / "bad.dxf"
    bad.write_text("not a dxf")
    assert_user_error(run_cli("layers", bad, "--json", tmp_path / "o.json"), "bad.dxf")
    assert not (tmp_path / "o.json").exists()


def test_a_segments_plan(tmp_path):
    doc = run_cli("layers", ROOT / "maps" / "office-segments.json", "--json", tmp_path / "l.json")
    assert doc.code == 0, doc
    rows = {r["name"]: r for r in json.loads((tmp_path / "l.json").read_text())["layers"]}
    assert {n: r["role"] for n, r in rows.items()} == {"furniture": "furniture",
                                                        "glass": "glass", "walls": "walls"}
    assert rows["walls"]["entities"] == {"SEGMENT": 6}
    assert rows["walls"]["length_m"] == pytest.approx(8 + 5 + 8 + 5 + 2.0 + 2.1)


#: Roles found on the shared real plans (the gallery of docs/plans-gallery.md).
REAL = {
    "dxf/ceco-house.dxf": {"wall high": "walls", "wall low": "walls",
                           "doorswindows": "windows", "names": "annotation",
                           "equipment": "furniture", "topography": "unknown"},
    "dxf/barcelona-pavilion.dxf": {"Walls": "walls", "Columns": "walls", "Doors": "doors",
                                   "Crystal": "glass", "Furniture": "furniture",
                                   "Flooring": "annotation"},
    "dxf/hal9k-hackerspace.dxf": {"0": "unknown", "Hatches": "annotation"},
}


@pytest.mark.realdata
@pytest.mark.parametrize("rel", sorted(REAL))
def test_real_plans(shared, rel, tmp_path):
    out = tmp_path / "l.json"
    result = run_cli("layers", shared(rel), "--json", out)
    assert result.code == 0, result
    roles = {r["name"]: r["role"] for r in json.loads(out.read_text())["layers"]}
    assert {k: roles[k] for k in REAL[rel]} == REAL[rel]


@pytest.mark.realdata
def test_door_symbols_on_the_real_plans(shared, tmp_path):
    counts = {}
    for rel in REAL:
        out = tmp_path / "l.json"
        assert run_cli("layers", shared(rel), "--json", out).code == 0
        counts[rel] = {r["name"]: r["door_symbols"] for r in
                       json.loads(out.read_text())["layers"] if r["door_symbols"]}
    assert counts["dxf/ceco-house.dxf"] == {"doorswindows": 3}      # the PUERTA blocks
    assert sum(counts["dxf/barcelona-pavilion.dxf"].values()) == 8
    assert counts["dxf/hal9k-hackerspace.dxf"] == {"0": 13, "Hatches": 1}


#: docs/plans-gallery.md: faces at 0.3 m / 2.0 m with the gallery's (edited) configs.
GALLERY = {"ceco-house": (830, 148), "barcelona-pavilion": (416, 226),
           "hal9k-hackerspace": (130, 130)}


@pytest.mark.realdata
@pytest.mark.parametrize("name", sorted(GALLERY))
def test_gallery_maps(shared, name, tmp_path):
    from lfcs.io.maps.mapjson import read_map

    config = ROOT / "docs" / "plans-gallery" / f"{name}.toml"
    out = tmp_path / "m.json"
    result = run_cli("convert", shared(f"dxf/{name}.dxf"), "--layer-config", config, "-o", out)
    assert result.code == 0, result
    m = read_map(out)
    assert (len(m.at_height(0.3)), len(m.at_height(2.0))) == GALLERY[name]
    text = " ".join((ROOT / "docs" / "plans-gallery.md").read_text().split())
    assert f"| {GALLERY[name][0]} / {GALLERY[name][1]} |" in text
    for picture in (f"{name}-0.3.png", f"{name}-2.0.png"):
        assert (ROOT / "docs" / "plans-gallery" / picture).stat().st_size < 40_000


def _gallery_script():
    import importlib.util

    spec = importlib.util.spec_from_file_location("plans_gallery",
                                                  ROOT / "scripts" / "plans_gallery.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.realdata
@pytest.mark.slow
@pytest.mark.parametrize("name", ["barcelona-pavilion", "hal9k-hackerspace"])
def test_gallery_audits_of_the_written_configs(shared, name, tmp_path):
    """docs/plans-gallery.md's audit table, as scripts/plans_gallery.py prints it (the house's
    written config, with its 6,500 plant lines, takes minutes: its row is not recomputed)."""
    config = ROOT / "docs" / "plans-gallery" / f"{name}.written.toml"
    out = tmp_path / "a.json"
    result = run_cli("audit", shared(f"dxf/{name}.dxf"), "--layer-config", config,
                     "--compare-heights", "0.3", "2.0", "--json", out, "-q")
    assert result.code == 0, result
    row = _gallery_script().audit_row(name, json.loads(out.read_text()))
    text = (ROOT / "docs" / "plans-gallery.md").read_text()
    assert row in text.splitlines(), row
    assert (ROOT / "docs" / "plans-gallery" / f"{name}-audit-2.0.png").stat().st_size < 40_000


def test_gallery_audit_rows_and_pictures_are_all_there():
    text = (ROOT / "docs" / "plans-gallery.md").read_text()
    for name in GALLERY:
        assert any(line.startswith(f"| {name} | ") for line in text.splitlines()), name
        assert (ROOT / "docs" / "plans-gallery" / f"{name}-audit-2.0.png").stat().st_size < 40_000
        assert f"plans-gallery/{name}-audit-2.0.png" in text


@pytest.mark.realdata
def test_an_ifc_model(shared, tmp_path):
    pytest.importorskip("ifcopenshell")
    out = tmp_path / "l.json"
    result = run_cli("layers", shared("ifc/AC20-FZK-Haus.ifc"), "--json", out)
    assert result.code == 0, result
    rows = {r["name"]: r for r in json.loads(out.read_text())["layers"]}
    assert {n: r["role"] for n, r in rows.items()} == {"IfcDoor": "doors", "IfcWall": "walls",
                                                        "IfcWindow": "windows"}
    assert rows["IfcWall"]["entities"] == {"IfcWall": 9}
    assert rows["IfcWall"]["extent_m"] == pytest.approx([12.0, 10.0], abs=0.05)


def test_convert_says_what_it_did_with_the_doors(written, tmp_path):
    out = tmp_path / "m.json"
    result = run_cli("convert", L_OFFICE, "--layer-config", written[2], "-o", out)
    assert result.code == 0, result
    assert "doors     5 door swing(s); 50 segments of door symbols left out (doorways open)" \
        in result.err, result
    result = run_cli("convert", L_OFFICE, "--layer-config", written[2], "--doors", "closed",
                     "-o", out)
    assert "5 closed leaves added (0-2.1 m)" in result.err, result
    assert_user_error(run_cli("convert", L_OFFICE, "--doors", "ajar", "-o", out), "--doors")
