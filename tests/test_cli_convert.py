import numpy as np
import pytest
from conftest import ROOT, assert_user_error, run_cli, shared_file

from lfcs.geometry import lines_to_frame
from lfcs.io.maps.mapjson import read_map

OFFICE = ROOT / "maps" / "office.dxf"
LAYERS = ROOT / "maps" / "office-layers.toml"
SEGMENTS = ROOT / "maps" / "office-segments.json"


@pytest.fixture(scope="module")
def office_map(tmp_path_factory):
    out = tmp_path_factory.mktemp("office") / "map.json"
    before = OFFICE.read_bytes()
    result = run_cli("convert", OFFICE, "--layer-config", LAYERS, "-o", out)
    assert result.code == 0, result
    assert OFFICE.read_bytes() == before
    return read_map(out), result


def test_office_summary(office_map):
    _, result = office_map
    err = result.err
    for needle in ("read      ARC 1, CIRCLE 4, INSERT 6, LINE 7, LWPOLYLINE 10",
                   "excluded  TEXT 6", "units     m (from $INSUNITS)", "clean-up  ",
                   "solid-boundary", "two-sided", "extents   x 0.00..20.00 m, y 0.00..12.00 m"):
        assert needle in err, (needle, err)


def test_office_heights_glass_and_orientation(office_map):
    m, _ = office_map
    assert set(m.layer) == {"walls", "columns", "doors", "furniture", "glass"}
    z = {layer: {tuple(v) for v in m.z[m.layer == layer]} for layer in set(m.layer)}
    assert z["furniture"] == {(0.0, 0.75)} and z["doors"] == {(0.0, 2.1)}
    assert z["walls"] == {(0.0, 3.0)}
    assert m.transparent[m.layer == "glass"].all() and not m.transparent[m.layer != "glass"].any()
    assert len(m.at_height(1.0)) < len(m) and "furniture" not in set(m.at_height(1.0).layer)
    # the outer ring: 4 faces outside (normals away from the building), 4 facing the rooms
    outer = m.select((m.layer == "walls") & np.isin(np.round(m.rho, 6), [0.0, -20.0, -12.0])
                     & ~m.two_sided)
    rho_f, _ = lines_to_frame(outer.rho, outer.alpha, (10, 6, 0))
    assert len(outer) == 4 and (rho_f < 0).all()
    # the single-line partition x = 10 (south rooms) is two-sided
    part = m.select((m.layer == "walls") & m.two_sided)
    assert len(part) == 2 and np.allclose(part.start[:, 0], 10) and np.allclose(part.end[:, 0], 10)
    # columns: 4 circles, every face looks away from its centre
    cols = m.select(m.layer == "columns")
    centres = np.array([(3.0, 3.7), (7.0, 3.7), (12.0, 2.5), (17.5, 1.2)])
    mid = 0.5 * (cols.start + cols.end)
    nearest = centres[np.argmin(np.linalg.norm(mid[:, None] - centres[None], axis=2), axis=1)]
    assert np.all(np.einsum("ij,ij->i", cols.normal, mid - nearest) > 0)
    # desks (rotated block references) are small solids: faces look outwards
    assert not m.two_sided[m.layer == "furniture"].any()


def test_office_height_option_and_seed(tmp_path):
    out = tmp_path / "m.json"
    result = run_cli("convert", OFFICE, "--layer-config", LAYERS, "--height", "2.5",
                     "--seed", "8,6", "-o", out)
    assert result.code == 0, result
    m = read_map(out)
    assert set(m.layer) == {"walls", "columns", "glass"} and "at height 2.5 m" in result.err


def test_segments_json_units_and_layers(tmp_path):
    out = tmp_path / "m.json"
    result = run_cli("convert", SEGMENTS, "--layers", "walls", "-o", out, "-q")
    assert result.code == 0 and result.err == "", result
    m = read_map(out)
    assert set(m.layer) == {"walls"} and len(m) == 4 + 2 * 2
    assert m.extents() == (0.0, 0.0, 8.0, 5.0)
    result = run_cli("convert", SEGMENTS, "--units", "mm", "-o", out, "-q")
    assert read_map(out).extents() == (0.0, 0.0, 0.8, 0.5)
    # mm makes an 80 cm building: the plausibility check names the likely unit even with -q
    assert "warning" in result.err and "likely" in result.err, result.err


def _garbage(tmp_path):
    p = tmp_path / "garbage.dxf"
    p.write_bytes(bytes(range(256)) * 16)
    return p


def _truncated(tmp_path):
    p = tmp_path / "truncated.dxf"
    data = OFFICE.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    return p


def _empty(tmp_path, name="empty.dxf"):
    p = tmp_path / name
    p.write_bytes(b"")
    return p


def _json(tmp_path, text):
    p = tmp_path / "plan.json"
    p.write_text(text)
    return p


def _nan_dxf(tmp_path):
    import ezdxf

    doc = ezdxf.new()
    doc.modelspace().add_line((0, 0), (1, 1))
    p = tmp_path / "nan.dxf"
    doc.saveas(p)
    text = p.read_text()
    marker = "AcDbLine\n 10\n0.0\n"
    assert marker in text
    p.write_text(text.replace(marker, "AcDbLine\n 10\nnan\n", 1))
    return p


BAD = {
    "garbage": (_garbage, ()),
    "truncated": (_truncated, ()),
    "empty-dxf": (_empty, ("empty",)),
    "empty-json": (lambda t: _empty(t, "empty.json"), ("empty",)),
    "nan-dxf": (_nan_dxf, ()),
    "nan-json": (lambda t: _json(t, '{"segments": [{"start": [NaN, 0], "end": [1, 0]}]}'),
                 ("NaN",)),
    "inf-json": (lambda t: _json(t, '{"segments": [{"start": [1e999, 0], "end": [1, 0]}]}'),
                 ("segments[0].start[0]",)),
    "wrong-type": (lambda t: _json(t, '{"segments": [{"start": [0, "x"], "end": [1, 0]}]}'),
                   ("segments[0].start[1]", "'x'")),
    "missing-field": (lambda t: _json(t, '{"segments": [{"start": [0, 0]}]}'),
                      ("segments[0].end", "Field required")),
    "wrong-faces": (lambda t: _json(t, '{"segments": [{"start": [0, 0], "end": [1, 0], '
                                       '"faces": "inside"}]}'), ("segments[0].faces", "'inside'")),
    "unknown-suffix": (lambda t: _json(t, "{}").rename(t / "plan.xyz") or t / "plan.xyz",
                       ("no plan reader", ".dxf", ".json")),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_is_one_line_exit_2_no_output(tmp_path, case):
    make, needles = BAD[case]
    plan = make(tmp_path)
    before = plan.read_bytes()
    out = tmp_path / "out" / "map.json"
    out.parent.mkdir()
    result = run_cli("convert", plan, "-o", out)
    assert_user_error(result, str(plan), *needles)
    assert not out.exists() and list(out.parent.iterdir()) == []
    assert plan.read_bytes() == before


def test_no_entities_on_selected_layers_lists_available(tmp_path):
    out = tmp_path / "m.json"
    result = run_cli("convert", OFFICE, "--layers", "roof*", "-o", out)
    assert_user_error(result, "no entities on the selected layers", "walls", "glass")
    assert not out.exists()
    result = run_cli("convert", SEGMENTS, "--layers", "roof*", "-o", out)
    assert_user_error(result, "available layers: furniture, glass, walls")
    assert not out.exists()


@pytest.mark.parametrize("args, needles", [
    (["--seed", "1;2"], ["--seed", "X,Y"]),
    (["--seed", "nan,2"], ["finite"]),
    (["--units", "furlong"], ["furlong"]),
    (["--layers", "walls", "--height", "9"], ["no map line exists at height 9 m"]),
    (["--layer-config", "missing.toml"], ["missing.toml", "no such file"]),
])
def test_bad_options(tmp_path, args, needles):
    out = tmp_path / "m.json"
    assert_user_error(run_cli("convert", SEGMENTS, *args, "-o", out), *needles)
    assert not out.exists()


def test_output_problems(tmp_path):
    assert_user_error(run_cli("convert", SEGMENTS, "-o", tmp_path / "nope" / "m.json"),
                      "does not exist")
    copy = tmp_path / "plan.json"
    copy.write_bytes(SEGMENTS.read_bytes())
    assert_user_error(run_cli("convert", copy, "-o", copy), "overwrite the input")
    assert copy.read_bytes() == SEGMENTS.read_bytes()


def test_existing_output_replaced_only_on_success(tmp_path):
    out = tmp_path / "m.json"
    out.write_text("old")
    bad = _json(tmp_path, '{"segments": []}')
    assert_user_error(run_cli("convert", bad, "-o", out), "segments")
    assert out.read_text() == "old"


REAL = {  # plan: (layer globs, plausible line range, extents (w, h) in metres)
    "ceco-house": (["wall*", "doorswindows"], (200, 1500), (34.4, 22.5)),
    "barcelona-pavilion": (["Walls", "Columns", "Crystal", "Doors"], (200, 1500), (50.3, 21.4)),
    # hal9k: 7.05 m, the walls; the door swings drawn outside the north wall are left out
    "hal9k-hackerspace": ([], (100, 800), (23.8, 7.05)),
}


@pytest.mark.realdata
@pytest.mark.parametrize("name", sorted(REAL))
def test_real_plans(tmp_path, name):
    plan = shared_file(f"dxf/{name}.dxf")
    layers, (lo, hi), (width, height) = REAL[name]
    out = tmp_path / "m.json"
    args = [a for layer in layers for a in ("--layers", layer)]
    result = run_cli("convert", plan, *args, "-o", out)
    assert result.code == 0, result
    m = read_map(out)
    assert lo <= len(m) <= hi
    x0, y0, x1, y1 = m.extents()
    assert abs((x1 - x0) - width) < 0.2 and abs((y1 - y0) - height) < 0.2
    rules = m.meta["rules"]
    one_sided = float(np.sum(m.lengths[~m.two_sided]) / np.sum(m.lengths))
    assert rules["solid-boundary"] > 0 and 0.0 < one_sided < 1.0
    assert f"{100 * one_sided:.0f}% of face length one-sided" in result.err


@pytest.mark.realdata
def test_real_plan_with_a_wrong_unit_warns_and_names_the_likely_unit(tmp_path):
    plan = shared_file("dxf/hal9k-hackerspace.dxf")  # drawn in cm
    out = tmp_path / "m.json"
    result = run_cli("convert", plan, "--units", "m", "-o", out, "-q")
    assert result.code == 0, result
    warnings = [l for l in result.err.splitlines() if "warning" in l]
    assert warnings and any("'cm'" in l or " cm" in l for l in warnings), result.err
