"""The IFC plan reader on the shared models (reference sections of ../shared/data/ifc/README.md)."""

import numpy as np
import pytest

pytest.importorskip("ifcopenshell", reason="IFC tests need the optional extra lfcs[ifc]")

from lfcs.io.plans.ifc.check import wall_figures  # noqa: E402
from lfcs.io.plans.ifc.model import find_storey, open_model  # noqa: E402
from lfcs.io.plans.ifc.reader import mesh_elements, read_ifc_plan, read_storey  # noqa: E402
from lfcs.mapping.plan import PlanReadOptions  # noqa: E402

HAUS, OFFICE = "ifc/AC20-FZK-Haus.ifc", "ifc/Office_A_20110811.ifc"


HEIGHTS = (0.3, 1.0, 2.0)
_CUTS = {}


def storey_cut(path, storey):
    """The storey read once at 0.3 / 1.0 / 2.0 m for every test of this module."""
    key = (str(path), storey)
    if key not in _CUTS:
        _CUTS[key] = read_storey(path, PlanReadOptions(storey=storey, heights=list(HEIGHTS)))
    return _CUTS[key]


#: The reference rows of ../shared/data/ifc/README.md "Wall sections" that give a total length
#: (the plain cut wall by wall: each wall's closed outline, contacts between walls included).
README_ROWS = [
    (HAUS, "0", 1.0, 100.4, (0, 0, 12, 10)),
    (HAUS, "0", 2.0, 100.4, (0, 0, 12, 10)),
    (OFFICE, "0", 1.0, 1603.7, (-0.50, -36.32, 50.04, 0.50)),
    (OFFICE, "0", 2.0, 1585.4, (-0.50, -36.32, 50.04, 0.50)),
]


@pytest.mark.realdata
@pytest.mark.parametrize("name, storey, h, length, box", README_ROWS)
def test_wall_figures_match_the_reference_sections(shared, name, storey, h, length, box):
    f = wall_figures(storey_cut(shared(name), storey), h)
    assert abs(f.cut_length - length) <= 0.02 * length  # the README's definition
    assert np.allclose(f.cut_extent, box, atol=0.01) and np.allclose(f.map_extent, box, atol=0.01)
    # like for like, the map's faces are the outline of the union of the same cuts; the
    # README's total also holds the faces where walls touch (several metres: not within 2 %)
    assert abs(f.map_length - f.outline_length) <= 0.02 * f.outline_length
    assert f.cut_length - f.map_length > 0.02 * length


def doc_rows():
    """The rows of docs/ifc.md's table of wall figures, by (model, storey, height)."""
    from conftest import ROOT

    out = {}
    for line in (ROOT / "docs" / "ifc.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 9 and cells[0] in ("FZK-Haus", "Office") and "×" in cells[8]:
            out[(cells[0], cells[1], float(cells[2]))] = cells[3:]
    return out


@pytest.mark.realdata
@pytest.mark.parametrize("name, label, storey", [
    (HAUS, "FZK-Haus", "Erdgeschoss"), (HAUS, "FZK-Haus", "Dachgeschoss"),
    (OFFICE, "Office", "Level 1"), (OFFICE, "Office", "Level 2"), (OFFICE, "Office", "Roof")])
def test_map_wall_faces_are_the_outline_of_the_walls(shared, name, label, storey):
    from lfcs.mapping.convert import plan_to_linemap

    cut = storey_cut(shared(name), storey)
    linemap, _ = plan_to_linemap(cut.plan)
    rows = doc_rows()
    if label == "Office":  # docs/ifc.md: no office door has glass, all are gaps
        assert not (cut.plan.layer == "IfcDoor").any()
    for h in HEIGHTS:
        f = wall_figures(cut, h)
        # no real wall face dropped: only where another element stands against a wall
        assert f.outline_length * 0.995 <= f.map_length <= f.outline_length + 0.01
        # and the conversion's clean-up keeps them (it drops railing-pipe crumbs only)
        at = linemap.at_height(h)
        wall = (at.layer == "IfcWall") & ~at.transparent
        kept = np.hypot(*(at.end[wall] - at.start[wall]).T).sum()
        assert abs(kept - f.map_length) <= 0.001 * f.map_length
        assert np.allclose(f.map_extent, f.cut_extent, atol=0.01)
        row = rows[(label, storey, h)]
        assert row[:3] == [f"{f.cut_length:.1f}", f"{f.outline_length:.1f}",
                           f"{f.map_length:.1f}"], (storey, h)
        x0, y0, x1, y1 = f.map_extent
        assert row[5] == f"{x1 - x0:.2f} × {y1 - y0:.2f}"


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
    solid = at1.select(~at1.transparent)
    for door, tri in meshes:
        centre = tri.reshape(-1, 3)[:, :2].mean(axis=0)
        assert _distance(solid.segments, centre).min() > 0.03  # no wall across the doorway
        glass = _near(at1.select(at1.layer == "IfcDoor"), centre, 0.4)
        # the glazed terrace door (its panes styled "Glas", transparency 0.88) is glass
        assert (len(glass) > 0) == (door.Name == "Terrassentuer"), door.Name
        assert glass.transparent.all()
        if len(glass):  # docs/ifc.md: panes 0.25-2.275 m high, a face 1.81 m long
            assert np.allclose(glass.z, [0.25, 2.275])
            assert np.hypot(*(glass.segments[:, 1] - glass.segments[:, 0]).T).max() == \
                pytest.approx(1.81, abs=0.005)


@pytest.mark.realdata
def test_convert_and_validate_through_the_cli(shared, cli, tmp_path):
    path = shared(HAUS)
    out = tmp_path / "haus.json"
    res = cli("convert", path, "-o", out, "--storey", "Erdgeschoss", "--heights", "0.3,1.0,2.0")
    assert res.code == 0, res
    from lfcs.io.maps.mapjson import read_map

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


@pytest.mark.realdata
@pytest.mark.slow
def test_office_audit_reports_per_room(shared, cli, tmp_path):
    # the issue's `lfcs audit model.ifc --storey 0 --compare-heights 0.3 2.0`, on 1 m cells
    out = tmp_path / "audit.json"
    res = cli("audit", shared(OFFICE), "--storey", "0", "--compare-heights", "0.3", "2.0",
              "--max-range", "5", "--resolution", "1.0", "--json", out)
    assert res.code == 0, res
    import json

    report = json.loads(out.read_text())
    rooms = report["rooms"]
    assert len(rooms) == 60  # the 60 IfcSpace of Level 1, with their names
    names = {r["name"] for r in rooms}
    assert {"CORRIDOR", "OPEN OFFICE", "MECH RM", "BREAK RM"} <= names
    audited = [r for r in rooms if r["cells"]]
    assert len(audited) >= 55 and all(0 <= r["fraction"] <= 1 for r in audited)
    assert any(r["fraction"] < 0.95 for r in audited if r["name"] == "CORRIDOR")
    assert "CORRIDOR" in res.err and "OPEN OFFICE" in res.err  # printed per room too
    assert [h["height"] for h in report["comparison"]["heights"]] == [0.3, 2.0]
