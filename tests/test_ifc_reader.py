"""The IFC plan reader on the shared models (reference sections of ../shared/data/ifc/README.md)."""

import numpy as np
import pytest

pytest.importorskip("ifcopenshell", reason="IFC tests need the optional extra lfcs[ifc]")

from lfcs.io.ifc.model import find_storey, open_model  # noqa: E402
from lfcs.io.ifc.reader import mesh_elements, read_ifc_plan  # noqa: E402
from lfcs.mapping.mesh_section import section_triangles  # noqa: E402
from lfcs.mapping.plan import PlanReadOptions  # noqa: E402

HAUS, OFFICE = "ifc/AC20-FZK-Haus.ifc", "ifc/Office_A_20110811.ifc"


def raw_wall_section(path, storey, h):
    """Total length and bbox of the plain triangle cut of the storey's walls (README method)."""
    model = open_model(path)
    st = find_storey(model, storey)
    walls = [e for e in model.elements(st) if e.is_a("IfcWall")]
    seg = np.concatenate([section_triangles(tri, st.elevation + h)[0]
                          for _, tri in mesh_elements(walls)])
    pts = seg.reshape(-1, 2)
    return np.hypot(*(seg[:, 1] - seg[:, 0]).T).sum(), pts.min(0), pts.max(0)


@pytest.mark.realdata
@pytest.mark.parametrize("name, h, length, lo, hi", [
    (HAUS, 1.0, 100.4, (0, 0), (12, 10)),
    (OFFICE, 1.0, 1603.7, (-0.50, -36.32), (50.04, 0.50)),
    (OFFICE, 2.0, 1585.4, (-0.50, -36.32), (50.04, 0.50)),
])
def test_wall_sections_match_the_reference(shared, name, h, length, lo, hi):
    total, pmin, pmax = raw_wall_section(shared(name), "0", h)
    assert abs(total - length) <= 0.02 * length
    assert np.allclose(pmin, lo, atol=0.01) and np.allclose(pmax, hi, atol=0.01)


def _at(plan, h):
    m = (plan.z[:, 0] <= h) & (h <= plan.z[:, 1])
    return plan.select(m)


def _near(plan, point, radius):
    """Faces passing within ``radius`` metres of ``point``."""
    return plan.select(_distance(plan.segments, point) < radius)


def _distance(seg, point):
    d = seg[:, 1] - seg[:, 0]
    w = np.clip(np.einsum("ij,ij->i", point - seg[:, 0], d) / np.einsum("ij,ij->i", d, d), 0, 1)
    return np.hypot(*(seg[:, 0] + w[:, None] * d - point).T)


@pytest.mark.realdata
def test_house_windows_are_glass_at_1_5_and_wall_at_0_5(shared):
    path = shared(HAUS)
    plan = read_ifc_plan(path, PlanReadOptions(storey="Erdgeschoss", heights=[0.5, 1.5]))
    model = open_model(path)
    st = find_storey(model, "0")
    windows = [e for e in model.elements(st) if e.is_a("IfcWindow")]
    assert len(windows) == 9
    for _, tri in mesh_elements(windows):
        centre = tri.reshape(-1, 3)[:, :2].mean(axis=0)
        low, high = _near(_at(plan, 0.5), centre, 0.4), _near(_at(plan, 1.5), centre, 0.4)
        assert len(low) and not low.transparent.any()  # the parapet below the sill
        assert high.transparent.any()  # the pane
        assert _distance(_at(plan, 1.5).select(~_at(plan, 1.5).transparent).segments,
                         centre).min() > 0.03  # no wall through the window at 1.5 m


@pytest.mark.realdata
def test_doors_are_gaps_at_1_0(shared):
    path = shared(HAUS)
    plan = read_ifc_plan(path, PlanReadOptions(heights=[1.0, 2.3]))
    model = open_model(path)
    doors = [e for e in model.elements(find_storey(model, "0")) if e.is_a("IfcDoor")]
    meshes = mesh_elements(doors)
    assert len(meshes) == 5
    at1 = _at(plan, 1.0)
    for _, tri in meshes:
        centre = tri.reshape(-1, 3)[:, :2].mean(axis=0)
        assert _distance(at1.segments, centre).min() > 0.03  # no face across the doorway
    assert not (_at(plan, 1.0).layer == "IfcDoor").any()


@pytest.mark.realdata
def test_convert_and_validate_through_the_cli(shared, cli, tmp_path):
    path = shared(HAUS)
    out = tmp_path / "haus.json"
    res = cli("convert", path, "-o", out, "--storey", "Erdgeschoss", "--heights", "0.3,1.0,2.0")
    assert res.code == 0, res
    from lfcs.io.mapjson import read_map

    m = read_map(out)
    assert m.transparent.any() and len(m.at_height(0.3)) and len(m.at_height(1.0))
    assert np.allclose(m.extents(), (0, 0, 12, 10), atol=0.01)
    res = cli("validate", path)
    assert res.code == 0 and "IFC4" in res.out and "Dachgeschoss 2.700 m" in res.out, res


def test_truncated_ifc_is_one_line_exit_2(cli, tmp_path):
    bad = tmp_path / "cut.ifc"
    bad.write_text("ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('x'),'2;1');\nDATA;\n#1=IFCWALL(")
    for args in (("validate", bad), ("convert", bad, "-o", tmp_path / "o.json")):
        res = cli(*args)
        assert res.code == 2 and "cut.ifc" in res.err and "Traceback" not in res.err, res
    assert not (tmp_path / "o.json").exists()


@pytest.mark.realdata
def test_a_real_model_cut_short_is_refused(shared, cli, tmp_path):
    cut = tmp_path / "half.ifc"
    cut.write_bytes(shared(HAUS).read_bytes()[:1_000_000])  # ifcopenshell would read half
    res = cli("convert", cut, "-o", tmp_path / "o.json")
    assert res.code == 2 and "half.ifc" in res.err and "truncated" in res.err, res


@pytest.mark.realdata
def test_unknown_storey_names_the_storeys(shared, cli, tmp_path):
    res = cli("convert", shared(HAUS), "-o", tmp_path / "o.json", "--storey", "Keller")
    assert res.code == 2 and "Erdgeschoss" in res.err, res
