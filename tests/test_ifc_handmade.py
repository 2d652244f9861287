"""The IFC reader on models the tests write themselves (tests/ifc_models.py)."""

import numpy as np
import pytest

pytest.importorskip("ifcopenshell", reason="IFC tests need the optional extra lfcs[ifc]")

from ifc_models import glazed_door_model, room_model  # noqa: E402

from lfcs.io.plans.ifc.model import open_model, summary  # noqa: E402
from lfcs.io.plans.ifc.reader import read_ifc_plan  # noqa: E402
from lfcs.mapping.plan import PlanReadOptions  # noqa: E402


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    return room_model(tmp_path_factory.mktemp("ifc") / "room.ifc")


def _at(plan, h):
    return plan.select((plan.z[:, 0] <= h) & (h <= plan.z[:, 1]))


def _covered(plan, y, x0, x1):
    """Length of faces on the line y = const within x0..x1 (horizontal faces only)."""
    s = plan.segments
    on = np.all(np.abs(s[:, :, 1] - y) < 1e-6, axis=1)
    lo, hi = np.minimum(s[on, 0, 0], s[on, 1, 0]), np.maximum(s[on, 0, 0], s[on, 1, 0])
    return float(np.clip(np.minimum(hi, x1) - np.maximum(lo, x0), 0, None).sum())


def test_structure_and_unit(room):
    model = open_model(room)
    assert model.schema == "IFC4" and model.unit == pytest.approx(0.001)
    assert [(s.name, s.elevation) for s in model.storeys] == [("Ground", 0.0), ("Upper", 3.0)]
    assert "Ground 0.000 m; Upper 3.000 m" in summary(model)


def test_door_is_a_gap_and_the_wall_closes_above_it(room):
    plan = read_ifc_plan(room, PlanReadOptions(storey="Ground", heights=[1.0, 2.5]))
    plan = plan.select(plan.layer == "IfcWall")
    # the south wall's inner face y = 0.2 between x = 0.2 and 6
    assert _covered(_at(plan, 1.0), 0.2, 1.0, 2.0) == 0.0
    assert _covered(_at(plan, 1.0), 0.2, 0.2, 6.0) == pytest.approx(4.8)
    assert _covered(_at(plan, 2.5), 0.2, 0.2, 6.0) == pytest.approx(5.8)


def test_window_is_wall_below_the_sill_and_glass_in_it(room):
    plan = read_ifc_plan(room, PlanReadOptions(storey="Ground", heights=[0.5, 1.5]))
    low, mid = _at(plan, 0.5), _at(plan, 1.5)
    assert _covered(low, 3.8, 3.0, 5.0) == pytest.approx(2.0)  # wall face below the sill
    assert _covered(mid, 3.8, 3.0, 5.0) == 0.0
    glass = mid.select(mid.transparent & (mid.layer == "IfcWindow"))
    assert _covered(glass, 3.85, 3.0, 5.0) == pytest.approx(2.0)
    z = glass.z[0]
    assert z[0] == pytest.approx(0.9) and z[1] == pytest.approx(2.1)
    assert not (low.layer == "IfcWindow").any()


def test_column_outline_faces_outwards(room):
    plan = read_ifc_plan(room, PlanReadOptions(storey="Ground", heights=[1.0]))
    col = plan.select(plan.layer == "IfcColumn")
    assert len(col) == 4 and np.allclose(col.z, [0.0, 3.0])
    d = col.segments[:, 1] - col.segments[:, 0]
    left = np.stack([-d[:, 1], d[:, 0]], axis=1)
    out = col.segments.mean(axis=1) - [4.5, 1.5]
    assert np.all(np.einsum("ij,ij->i", left, out) > 0)  # free space outside, on the left


def test_wall_through_two_storeys_is_in_both(room):
    for storey, z in (("Ground", (0.0, 3.0)), ("Upper", (0.0, 3.0))):
        plan = read_ifc_plan(room, PlanReadOptions(storey=storey, heights=[1.0]))
        face = plan.select(np.all(np.abs(plan.segments[:, :, 1] + 2.0) < 1e-6, axis=1))
        assert len(face) == 1 and np.allclose(face.z[0], z)


def test_curtain_wall_panel_is_transparent(room):
    plan = read_ifc_plan(room, PlanReadOptions(storey="Ground", heights=[1.0]))
    pane = plan.select(plan.layer == "IfcPlate")
    assert len(pane) == 4 and pane.transparent.all()


def test_space_is_a_named_room(room):
    plan = read_ifc_plan(room, PlanReadOptions(storey="0", heights=[1.0]))
    assert [r["name"] for r in plan.rooms] == ["LAB"]
    ring = np.array(plan.rooms[0]["polygon"])
    assert np.allclose(ring.min(0), [0.2, 0.2]) and np.allclose(ring.max(0), [5.98, 3.8])


def test_audit_reports_per_room(room, cli, tmp_path):
    out = tmp_path / "audit.json"
    res = cli("audit", room, "--storey", "Ground", "--compare-heights", "0.5", "1.5",
              "--json", out, "--resolution", "0.5")
    assert res.code == 0 and "LAB" in res.err, res
    import json

    rooms = json.loads(out.read_text())["rooms"]
    assert rooms[0]["name"] == "LAB" and rooms[0]["cells"] > 0


def test_glazed_door_is_glass_where_glazed_and_a_gap_elsewhere(tmp_path):
    path = glazed_door_model(tmp_path / "doors.ifc")
    plan = read_ifc_plan(path, PlanReadOptions(heights=[0.2, 1.0, 2.0]))
    doors = plan.select(plan.layer == "IfcDoor")
    assert doors.transparent.all()  # a door is never an opaque face
    # the styled pane (x 1-2.8) only over its own heights, not the kick plate and top rail
    pane = doors.select(doors.segments[:, :, 0].max(axis=1) < 3.0)
    assert len(pane) == 4 and np.allclose(pane.z, [0.4, 1.9])
    assert _covered(pane, 0.15, 0.0, 7.0) == pytest.approx(1.8)
    # the leaf of material "Float glass" (no style): glass over the door's height
    leaf = doors.select((doors.segments[:, :, 0].min(axis=1) > 5.0) &
                        (doors.segments[:, :, 0].max(axis=1) < 7.0))
    assert len(leaf) == 4 and np.allclose(leaf.z, [0.0, 2.1])
    # the leaf whose (opaque) style is named "Glazing"
    named = doors.select(doors.segments[:, :, 0].min(axis=1) > 7.0)
    assert len(named) == 4 and np.allclose(named.z, [0.0, 2.1])
    # the plain door is a gap, and no glass is left at 0.2 m in the glazed door
    assert not len(doors.select((doors.segments[:, :, 0].mean(axis=1) > 3.4) &
                                (doors.segments[:, :, 0].mean(axis=1) < 4.6)))
    low = _at(plan, 0.2)
    assert _covered(low, 0.0, 1.0, 2.8) == 0.0 and _covered(low, 0.2, 3.5, 4.5) == 0.0
    assert plan.counts["read"]["IfcDoor"] == 3  # the doors with glass


def test_simulated_robot_stays_in_the_rooms_of_a_converted_model(room, cli, tmp_path):
    lmap, log, truth = tmp_path / "room.json", tmp_path / "run.jsonl", tmp_path / "truth.csv"
    assert cli("convert", room, "--storey", "Ground", "-o", lmap).code == 0
    res = cli("simulate", lmap, "--height", "1.0", "--seconds", "20", "--people", "2",
              "--rate", "1", "-o", log, "--truth", truth)
    assert res.code == 0, res
    free = float(res.out.split(" m² free")[0].rsplit(",", 1)[1])
    assert 17 < free < 21  # the LAB (5.78 x 3.6 m) less the column and the clearance
    xy = np.loadtxt(truth, delimiter=",", skiprows=1, usecols=(1, 2))
    assert len(xy) >= 20
    assert ((xy > [0.2, 0.2]) & (xy < [5.98, 3.8])).all()  # never out through the door


def test_simulate_reads_the_model_like_audit(room, cli, tmp_path):
    """``lfcs simulate MODEL.ifc --storey``: the spaces are the free space, and the bytes are
    those of simulating the model converted at the laser height."""
    lmap = tmp_path / "room.json"
    assert cli("convert", room, "--storey", "Ground", "--heights", "1.0", "-o", lmap).code == 0
    args = ["--height", "1.0", "--seconds", "10", "--people", "2", "--rate", "2"]
    direct = cli("simulate", room, "--storey", "0", *args, "-o", tmp_path / "a.jsonl",
                 "--truth", tmp_path / "a.csv")
    assert direct.code == 0, direct
    free = float(direct.out.split(" m² free")[0].rsplit(",", 1)[1])
    assert 17 < free < 21  # the LAB (5.78 x 3.6 m) less the column and the clearance
    xy = np.loadtxt(tmp_path / "a.csv", delimiter=",", skiprows=1, usecols=(1, 2))
    assert ((xy > [0.2, 0.2]) & (xy < [5.98, 3.8])).all()
    assert cli("simulate", lmap, *args, "-o", tmp_path / "b.jsonl", "--truth",
               tmp_path / "b.csv").code == 0
    assert (tmp_path / "a.jsonl").read_bytes() == (tmp_path / "b.jsonl").read_bytes()
    bad = cli("simulate", room, "--storey", "Attic", *args, "-o", tmp_path / "c.jsonl",
              "--truth", tmp_path / "c.csv")
    assert bad.code == 2 and "no storey 'Attic'" in bad.err
    bad = cli("simulate", lmap, "--storey", "0", *args, "-o", tmp_path / "c.jsonl",
              "--truth", tmp_path / "c.csv")
    assert bad.code == 2 and "--storey applies to building models" in bad.err
    assert not (tmp_path / "c.jsonl").exists()


def test_signoff_walks_the_spaces_of_a_storey(room, cli, tmp_path):
    import json

    res = cli("signoff", room, "--storey", "Ground", "--heights", "1.0", "--people", "2",
              "--seconds", "5", "--runs", "1", "--json", tmp_path / "s.json", "-q")
    assert res.code == 0, res
    row = json.loads((tmp_path / "s.json").read_text())["rows"][0]
    assert 2 / 21 * 100 < row["people_per_100m2"] < 2 / 17 * 100   # 2 people in the LAB
    assert row["scans"] == 21 and row["mean_position_m"] < 0.05
