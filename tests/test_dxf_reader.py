"""DXF import: known answers on synthetic drawings, real plans, bad input."""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest
from dxf_builders import double_wall, nested_blocks, new_doc, room, save
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.errors import InputError
from lfcs.io.plans.dxf_curves import MAX_ARC_STEP, arc_points, bulge_arcs
from lfcs.io.plans.dxf_document import resolve_units
from lfcs.io.plans.dxf_reader import read_dxf_plan
from lfcs.mapping.layers import LayerConfig
from lfcs.mapping.plan import PlanReadOptions

EXACT = 1e-9


def read(path, **options):
    return read_dxf_plan(path, PlanReadOptions(**options))


def segment_set(segments, ndigits=9):
    """Undirected segments as a sorted list of rounded tuples (order-free compare)."""
    out = []
    for a, b in np.asarray(segments).reshape(-1, 2, 2):
        pair = sorted([tuple(np.round(a, ndigits) + 0.0), tuple(np.round(b, ndigits) + 0.0)])
        out.append(tuple(pair))
    return sorted(out)


def max_sagitta(vertices, center, radius):
    """Largest distance between a chord midpoint and the circle."""
    mids = (vertices[:-1] + vertices[1:]) / 2
    return float(np.max(radius - np.hypot(*(mids - center).T)))


# --- straight geometry ---------------------------------------------------------------

def test_room_of_lines_exact(tmp_path):
    doc = new_doc()
    corners = room(doc, 4.0, 3.0, origin=(1.5, -2.0))
    plan = read(save(doc, tmp_path))
    expected = np.array([[a, b] for a, b in zip(corners, corners[1:] + corners[:1])])
    assert np.abs(plan.segments - expected).max() <= EXACT
    assert list(plan.layer) == ["walls"] * 4
    assert all(plan.handle) and len(set(plan.handle)) == 4
    assert np.all(plan.z == [-np.inf, np.inf])
    assert list(plan.faces) == ["auto"] * 4 and np.all(plan.sigma == 0.02)
    assert not plan.transparent.any()
    assert (plan.units, plan.units_source, plan.scale) == ("m", "$INSUNITS", 1.0)
    assert plan.counts["read"] == {"LINE": 4} and plan.layers == ["walls"]


def test_double_and_single_line_walls(tmp_path):
    doc = new_doc()
    double_wall(doc, 5.0, 0.2)
    doc.modelspace().add_line((0, 3), (5, 3), dxfattribs={"layer": "partition"})
    plan = read(save(doc, tmp_path))
    assert segment_set(plan.segments) == segment_set(
        [[(0, 0), (5, 0)], [(0, 0.2), (5, 0.2)], [(0, 0), (0, 0.2)], [(5, 0), (5, 0.2)],
         [(0, 3), (5, 3)]])
    assert sorted(set(plan.layer)) == ["partition", "walls"]


def test_thickness_and_elevation_give_heights(tmp_path):
    doc = new_doc()
    msp = doc.modelspace()
    msp.add_line((0, 0, 0.5), (4, 0, 0.5), dxfattribs={"thickness": 2.5})
    msp.add_line((0, 1, 1.0), (4, 1, 1.0), dxfattribs={"thickness": -0.25})
    msp.add_line((0, 2, 7.0), (4, 2, 7.0))
    plan = read(save(doc, tmp_path))
    assert np.allclose(plan.z[0], [0.5, 3.0], atol=EXACT)
    assert np.allclose(plan.z[1], [0.75, 1.0], atol=EXACT)
    assert np.all(plan.z[2] == [-np.inf, np.inf])


def test_layer_config_height_overrides_thickness(tmp_path):
    doc = new_doc()
    doc.modelspace().add_line((0, 0), (4, 0), dxfattribs={"thickness": 2.5, "layer": "Desk"})
    config = LayerConfig.model_validate({"layer": [{"pattern": "desk*", "z": [0, 0.75],
                                                    "sigma": 0.05, "transparent": True}]})
    plan = read(save(doc, tmp_path), layer_config=config)
    assert list(plan.z[0]) == [0.0, 0.75]
    assert plan.sigma[0] == 0.05 and plan.transparent[0]


# --- blocks ---------------------------------------------------------------------------

def test_nested_mirrored_rotated_scaled_blocks(tmp_path):
    doc = new_doc()
    insert, expected = nested_blocks(doc)
    plan = read(save(doc, tmp_path))
    assert np.abs(plan.segments - expected).max() <= EXACT
    assert list(plan.layer) == ["doors", "fixed"]  # layer "0" takes the INSERT's layer
    assert list(plan.handle) == [insert.dxf.handle] * 2
    assert plan.counts["read"] == {"INSERT": 1}
    assert plan.counts["blocks"]["read"] == {"LINE": 2}


def test_minsert_array(tmp_path):
    doc = new_doc()
    blk = doc.blocks.new("POST")
    blk.add_line((0, 0), (0.5, 0))
    doc.modelspace().add_blockref("POST", (1, 2), dxfattribs={
        "column_count": 3, "row_count": 2, "column_spacing": 2.0, "row_spacing": 3.0,
        "rotation": 90.0})
    plan = read(save(doc, tmp_path))
    # the array grid is rotated with the block: columns along +y, rows along -x
    expected = []
    for row in range(2):
        for col in range(3):
            base = np.array([1.0, 2.0]) + col * 2.0 * np.array([0, 1])
            base += row * 3.0 * np.array([-1, 0])
            expected.append([base, base + [0, 0.5]])
    assert segment_set(plan.segments) == segment_set(expected)


def test_block_base_point_and_thickness_scaled(tmp_path):
    doc = new_doc()
    blk = doc.blocks.new("COL", base_point=(1, 1))
    blk.add_line((1, 1), (2, 1), dxfattribs={"thickness": 1.0})
    doc.modelspace().add_blockref("COL", (5, 5), dxfattribs={"zscale": 2.0})
    plan = read(save(doc, tmp_path))
    assert np.abs(plan.segments[0] - [[5, 5], [6, 5]]).max() <= EXACT
    assert np.allclose(plan.z[0], [0.0, 2.0])


def test_self_referencing_block_is_an_input_error(tmp_path):
    doc = new_doc()
    blk = doc.blocks.new("LOOP")
    blk.add_line((0, 0), (1, 0))
    blk.add_blockref("LOOP", (1, 0))
    doc.modelspace().add_blockref("LOOP", (0, 0))
    path = save(doc, tmp_path)
    with pytest.raises(InputError, match="contains itself"):
        read(path)


# --- curves ---------------------------------------------------------------------------

def test_bulged_lwpolyline(tmp_path):
    doc = new_doc()
    # (0,0) -> (2,0) with bulge 1: a counter-clockwise half circle, centre (1,0), below
    doc.modelspace().add_lwpolyline([(0, 0, 0, 0, 1.0), (2, 0, 0, 0, 0), (2, 2, 0, 0, 0)],
                                    format="xyseb")
    plan = read(save(doc, tmp_path))
    seg = plan.segments
    assert np.abs(seg[0, 0] - [0, 0]).max() <= EXACT
    assert np.abs(seg[-1] - [[2, 0], [2, 2]]).max() <= EXACT
    arc = np.vstack([seg[:-1, 0], seg[-2, 1]])
    assert np.abs(arc[-1] - [2, 0]).max() <= EXACT
    assert np.abs(np.hypot(*(arc - [1, 0]).T) - 1.0).max() <= EXACT
    assert arc[1:-1, 1].max() < 0
    assert 0 < max_sagitta(arc, [1, 0], 1.0) <= 0.01
    assert np.all(np.diff(np.unwrap(np.arctan2(arc[:, 1], arc[:, 0] - 1))) > 0)  # ccw


def test_circle_column_within_sagitta(tmp_path):
    doc = new_doc()
    doc.modelspace().add_circle((5, 5), 0.15, dxfattribs={"layer": "Columns"})
    plan = read(save(doc, tmp_path), sagitta=0.001)
    verts = np.vstack([plan.segments[:, 0], plan.segments[-1:, 1]])
    assert np.abs(verts[0] - verts[-1]).max() <= EXACT  # closed
    assert np.abs(np.hypot(*(verts - 5).T) - 0.15).max() <= EXACT
    assert max_sagitta(verts, [5, 5], 0.15) <= 0.001
    assert np.all(plan.segments[1:, 0] == plan.segments[:-1, 1])  # chained
    assert plan.counts["read"] == {"CIRCLE": 1}


def test_arc_with_flipped_extrusion(tmp_path):
    doc = new_doc()
    doc.modelspace().add_arc((1, 0), 0.5, 0, 90, dxfattribs={"extrusion": (0, 0, -1)})
    plan = read(save(doc, tmp_path))
    verts = np.vstack([plan.segments[:, 0], plan.segments[-1:, 1]])
    # OCS x is WCS -x: centre (-1, 0), from OCS (1.5, 0) = WCS (-1.5, 0) to (-1, 0.5)
    assert np.abs(verts[0] - [-1.5, 0]).max() <= EXACT
    assert np.abs(verts[-1] - [-1, 0.5]).max() <= EXACT
    assert np.abs(np.hypot(*(verts - [-1, 0]).T) - 0.5).max() <= EXACT


def _dense_distance_to_polyline(samples, segments):
    a, b = segments[:, 0], segments[:, 1]
    ab = b - a
    t = np.clip(np.einsum("kij,ij->ki", samples[:, None] - a, ab) / np.einsum("ij,ij->i", ab, ab),
                0, 1)
    closest = a + t[..., None] * ab
    return np.min(np.linalg.norm(samples[:, None] - closest, axis=2), axis=1)


def test_spline_wall_within_sagitta(tmp_path):
    doc = new_doc()
    fit = [(0, 0), (3, 1), (6, -1), (9, 0.5)]
    spline = doc.modelspace().add_spline(fit)
    samples = np.array([tuple(p)[:2] for p in spline.construction_tool().points(
        np.linspace(0, spline.construction_tool().max_t, 2000))])
    plan = read(save(doc, tmp_path), sagitta=0.01)
    assert np.abs(plan.segments[0, 0] - samples[0]).max() <= 1e-9
    assert np.abs(plan.segments[-1, 1] - samples[-1]).max() <= 1e-9
    assert _dense_distance_to_polyline(samples, plan.segments).max() <= 0.01
    assert len(plan) >= 10


def test_ellipse_within_sagitta(tmp_path):
    doc = new_doc()
    doc.modelspace().add_ellipse((1, 2), major_axis=(2, 0), ratio=0.5)
    plan = read(save(doc, tmp_path), sagitta=0.005)
    verts = plan.segments[:, 0] - [1, 2]
    assert np.abs((verts[:, 0] / 2) ** 2 + verts[:, 1] ** 2 - 1).max() <= 1e-9
    t = np.linspace(0, 2 * np.pi, 4000)
    samples = np.column_stack([1 + 2 * np.cos(t), 2 + np.sin(t)])
    assert _dense_distance_to_polyline(samples, plan.segments).max() <= 0.005


# --- units ----------------------------------------------------------------------------

@pytest.mark.parametrize("insunits, unit, scale", [(4, "mm", 0.001), (5, "cm", 0.01),
                                                   (1, "in", 0.0254), (2, "ft", 0.3048)])
def test_insunits_scale_to_metres(tmp_path, insunits, unit, scale):
    doc = new_doc(insunits)
    doc.modelspace().add_line((100, 200), (1100, 200))
    plan = read(save(doc, tmp_path))
    assert (plan.units, plan.units_source, plan.scale) == (unit, "$INSUNITS", scale)
    assert np.abs(plan.segments[0] - np.array([[100, 200], [1100, 200]]) * scale).max() <= EXACT


def test_units_override_and_unitless_default(tmp_path):
    doc = new_doc(0)
    doc.modelspace().add_line((0, 0), (250, 0))
    path = save(doc, tmp_path)
    plan = read(path)
    assert (plan.units, plan.units_source, plan.scale) == ("m", "default", 1.0)
    plan = read(path, units="cm")
    assert (plan.units, plan.units_source) == ("cm", "--units")
    assert abs(plan.segments[0, 1, 0] - 2.5) <= EXACT


def test_sagitta_is_in_metres_whatever_the_unit(tmp_path):
    plans = []
    for insunits, radius in ((6, 0.9), (4, 900.0)):
        doc = new_doc(insunits)
        doc.modelspace().add_arc((0, 0), radius, 0, 90)
        plans.append(read(save(doc, tmp_path, f"u{insunits}.dxf"), sagitta=0.001))
    assert len(plans[0]) == len(plans[1]) > 4
    assert np.abs(plans[0].segments - plans[1].segments).max() <= EXACT


def test_unknown_units_is_an_input_error(tmp_path):
    doc = new_doc()
    room(doc)
    path = save(doc, tmp_path)
    with pytest.raises(InputError, match="unknown --units 'yd'") as err:
        read(path, units="yd")
    assert err.value.path == str(path)
    assert resolve_units(99, None) == ("m", "default", 1.0)


# --- layers and counts ----------------------------------------------------------------

def _layered(tmp_path):
    doc = new_doc()
    room(doc, layer="Wall High")
    room(doc, 1, 1, layer="wall low", origin=(10, 10))
    room(doc, 0.5, 0.5, layer="Furniture", origin=(1, 1))
    msp = doc.modelspace()
    msp.add_text("Kitchen", dxfattribs={"layer": "names"})
    msp.add_mtext("note", dxfattribs={"layer": "names"})
    msp.add_point((1, 1), dxfattribs={"layer": "Furniture"})
    hatch = msp.add_hatch(dxfattribs={"layer": "Furniture"})
    hatch.paths.add_polyline_path([(0, 0), (1, 0), (1, 1)])
    return save(doc, tmp_path)


def test_layer_globs_case_insensitive(tmp_path):
    path = _layered(tmp_path)
    plan = read(path, layers=["WALL*"])
    assert sorted(set(plan.layer)) == ["Wall High", "wall low"] and len(plan) == 8
    assert plan.counts["read"] == {"LINE": 8}
    assert plan.counts["excluded"] == {"HATCH": 1, "LINE": 4, "MTEXT": 1, "POINT": 1, "TEXT": 1}
    assert plan.layers == ["Furniture", "Wall High", "wall low"]


def test_skipped_entities_counted(tmp_path):
    plan = read(_layered(tmp_path))
    assert plan.counts["read"] == {"LINE": 12}
    assert plan.counts["skipped"] == {"HATCH": 1, "MTEXT": 1, "POINT": 1, "TEXT": 1}


def test_layer_config_include_and_first_match(tmp_path):
    config = LayerConfig.model_validate({
        "defaults": {"include": False},
        "layer": [{"pattern": "wall low", "include": False},
                  {"pattern": "wall*", "include": True, "z": [0, 3]}]})
    plan = read(_layered(tmp_path), layer_config=config)
    assert set(plan.layer) == {"Wall High"}
    assert np.all(plan.z == [0, 3])


def test_no_entities_on_selected_layers_lists_available(tmp_path):
    path = _layered(tmp_path)
    with pytest.raises(InputError, match=r"no entities on the selected layers "
                                         r"\(available: Furniture, Wall High, wall low\)"):
        read(path, layers=["doors*"])


def test_progress_reports_completion(tmp_path):
    calls = []
    read(_layered(tmp_path), progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1][0] == calls[-1][1] == 16


def test_registry_dispatches_dxf_suffix(tmp_path):
    from lfcs.components import PlanReader
    from lfcs.plugins.manager import load_registries

    spec = load_registries().plan_readers.for_suffix(tmp_path / "PLAN.DXF")
    assert spec.name == "dxf"
    reader = spec.factory(spec.params())
    assert isinstance(reader, PlanReader)
    doc = new_doc()
    room(doc)
    assert len(reader.read(save(doc, tmp_path), PlanReadOptions())) == 4


# --- bad input ------------------------------------------------------------------------

def _valid_dxf_bytes(tmp_path):
    doc = new_doc()
    room(doc)
    return save(doc, tmp_path, "good.dxf").read_bytes()


@pytest.mark.parametrize("make, needle", [
    (lambda good: good[: len(good) // 2], "truncated DXF file"),
    (lambda good: good[: len(good) // 3 + 1], "truncated DXF file"),
    (lambda good: good.replace(b"\n  8\n", b"\n  x\n", 1), "not a valid DXF file"),
    (lambda good: good[: good.rindex(b"EOF")], "truncated"),
    (lambda good: good[: good.rindex(b"ENDSEC")], "truncated"),
    (lambda good: bytes(range(256)) * 40, "not a DXF file"),
    (lambda good: b"", "file is empty"),
    (lambda good: b"\n  \n", "file is empty"),
    (lambda good: b"hello\nworld\n", "not a DXF file"),
])
def test_bad_files_are_input_errors(tmp_path, make, needle):
    path = tmp_path / "bad.dxf"
    path.write_bytes(make(_valid_dxf_bytes(tmp_path)))
    with pytest.raises(InputError, match=needle) as err:
        read(path)
    assert err.value.path == str(path)


def test_drawing_without_geometry(tmp_path):
    doc = new_doc()
    doc.modelspace().add_text("nothing here")
    doc.modelspace().add_point((1, 1))
    with pytest.raises(InputError, match=r"no line geometry in the modelspace "
                                         r"\(skipped: POINT 1, TEXT 1\)"):
        read(save(doc, tmp_path))


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        read(tmp_path / "nope.dxf")
    with pytest.raises(InputError, match="is a directory"):
        read(tmp_path)


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_coordinates_name_the_entity(tmp_path, value):
    doc = new_doc()
    room(doc)
    line = doc.modelspace().add_line((0, 0), (123.456, 1))
    text = save(doc, tmp_path).read_text().replace("123.456", value)
    path = tmp_path / "nonfinite.dxf"
    path.write_text(text)
    with pytest.raises(InputError, match=f"entity {line.dxf.handle} \\(LINE\\): non-finite"):
        read(path)


def test_non_finite_circle_radius(tmp_path):
    doc = new_doc()
    circle = doc.modelspace().add_circle((0, 0), 0.123456)
    path = tmp_path / "c.dxf"
    path.write_text(save(doc, tmp_path).read_text().replace("0.123456", "nan"))
    with pytest.raises(InputError, match=f"entity {circle.dxf.handle} \\(CIRCLE\\)"):
        read(path)


# --- real plans -----------------------------------------------------------------------

REAL = {  # file: (min, max segments, extents in metres from the data README, tolerance)
    "dxf/ceco-house.dxf": (1500, 20000, (43.1, 32.6), 0.5),
    "dxf/barcelona-pavilion.dxf": (1500, 20000, (52.0, 22.75), 1.0),
    "dxf/hal9k-hackerspace.dxf": (50, 1000, (23.8, 7.4), 0.8),  # 85: its 14 doors left out
}


@pytest.mark.realdata
@pytest.mark.parametrize("rel", sorted(REAL))
def test_real_plans(shared, rel):
    path = shared(rel)
    before = hashlib.sha256(path.read_bytes()).hexdigest()
    lo, hi, extents, tol = REAL[rel]
    plan = read(path)
    assert lo <= len(plan) <= hi
    size = plan.segments.reshape(-1, 2).max(0) - plan.segments.reshape(-1, 2).min(0)
    assert np.all(np.abs(size - extents) <= tol), size
    assert np.isfinite(plan.segments).all()
    assert hashlib.sha256(path.read_bytes()).hexdigest() == before  # input untouched


@pytest.mark.realdata
def test_ceco_house_counts_and_layers(shared):
    plan = read(shared("dxf/ceco-house.dxf"))
    assert plan.counts["read"] == {"ARC": 9, "CIRCLE": 18, "INSERT": 29, "LINE": 628,
                                   "LWPOLYLINE": 1}
    assert plan.counts["skipped"] == {"DIMENSION": 6, "HATCH": 4, "MTEXT": 12, "POINT": 4}
    assert {"wall high", "wall low", "doorswindows"} <= set(plan.layers)
    walls = read(shared("dxf/ceco-house.dxf"), layers=["wall*"])
    assert set(walls.layer) == {"wall high", "wall low"}
    assert sum(walls.counts["read"].values()) == 193  # entities on 'wall high'/'wall low'
    assert set(walls.counts["read"]) <= {"LINE", "ARC"}


@pytest.mark.realdata
def test_hal9k_declares_centimetres(shared):
    plan = read(shared("dxf/hal9k-hackerspace.dxf"))
    assert (plan.units, plan.units_source, plan.scale) == ("cm", "$INSUNITS", 0.01)
    # arc B2 has radius 0: counted as skipped, not read (issue #14: no silent drops)
    assert plan.counts["read"] == {"ARC": 14, "LINE": 80, "LWPOLYLINE": 3}
    assert plan.counts["skipped"]["ARC (radius <= 0)"] == 1
    assert math.isclose(plan.segments[..., 0].max(), 23.82, abs_tol=1e-9)


# --- more entity kinds ----------------------------------------------------------------

def test_polyline_2d_with_bulge_and_3d_polyline(tmp_path):
    doc = new_doc()
    msp = doc.modelspace()
    poly2d = msp.add_polyline2d([(0, 0), (2, 0), (2, 2)], dxfattribs={"layer": "p2"})
    poly2d.vertices[0].dxf.bulge = -1.0  # clockwise half circle above the chord
    poly2d.close(True)
    msp.add_polyline3d([(5, 5, 0), (6, 5, 1), (6, 6, 2)], dxfattribs={"layer": "p3"})
    plan = read(save(doc, tmp_path))
    p2 = plan.segments[plan.layer == "p2"]
    arc = np.vstack([p2[:-2, 0], p2[-3:-2, 1]])
    assert np.abs(np.hypot(*(arc - [1, 0]).T) - 1).max() <= EXACT
    assert arc[1:-1, 1].min() > 0  # clockwise from (0,0) to (2,0) passes above
    assert np.abs(p2[-2:] - [[[2, 0], [2, 2]], [[2, 2], [0, 0]]]).max() <= EXACT  # closed
    p3 = plan.segments[plan.layer == "p3"]
    assert np.abs(p3 - [[[5, 5], [6, 5]], [[6, 5], [6, 6]]]).max() <= EXACT
    assert plan.counts["read"] == {"POLYLINE": 2}


def test_closed_lwpolyline_with_elevation_and_thickness(tmp_path):
    doc = new_doc()
    doc.modelspace().add_lwpolyline([(0, 0), (1, 0), (1, 1)], close=True, dxfattribs={
        "elevation": 0.25, "thickness": 2.0})
    plan = read(save(doc, tmp_path))
    assert np.abs(plan.segments - [[[0, 0], [1, 0]], [[1, 0], [1, 1]], [[1, 1], [0, 0]]]).max() \
        <= EXACT
    assert np.allclose(plan.z, [0.25, 2.25])


def test_insert_with_flipped_extrusion_mirrors(tmp_path):
    doc = new_doc()
    blk = doc.blocks.new("B")
    blk.add_line((0, 0), (1, 0))
    doc.modelspace().add_blockref("B", (2, 3), dxfattribs={"extrusion": (0, 0, -1)})
    plan = read(save(doc, tmp_path))
    # OCS (x, y) is WCS (-x, y): block (0,0)->(1,0) at OCS (2,3) lands at (-2,3)->(-3,3)
    assert np.abs(plan.segments[0] - [[-2, 3], [-3, 3]]).max() <= EXACT


def test_block_matches_ezdxf_explode(tmp_path):
    """The cached block expansion agrees with ezdxf's own virtual entities."""
    doc = new_doc()
    insert, _ = nested_blocks(doc)
    plan = read(save(doc, tmp_path))
    lines = []
    stack = [insert]
    while stack:
        for child in stack.pop().virtual_entities():
            if child.dxftype() == "INSERT":
                stack.append(child)
            else:
                lines.append([tuple(child.dxf.start)[:2], tuple(child.dxf.end)[:2]])
    assert segment_set(plan.segments) == segment_set(lines)


def test_partial_ellipse_and_zero_radius_circle(tmp_path):
    doc = new_doc()
    msp = doc.modelspace()
    msp.add_ellipse((0, 0), major_axis=(0, 3), ratio=0.5, start_param=0, end_param=math.pi / 2)
    msp.add_circle((9, 9), 0.0)
    plan = read(save(doc, tmp_path))
    assert np.abs(plan.segments[0, 0] - [0, 3]).max() <= 1e-9   # param 0: the major axis end
    assert np.abs(plan.segments[-1, 1] - [-1.5, 0]).max() <= 1e-9
    # the zero-radius circle gives no segment and is counted as skipped (issue #14)
    assert plan.counts["read"] == {"ELLIPSE": 1}
    assert plan.counts["skipped"] == {"CIRCLE (radius <= 0)": 1}


def test_reading_prints_nothing(tmp_path):
    import subprocess
    import sys

    doc = new_doc()
    room(doc)
    path = save(doc, tmp_path)
    code = ("import sys; from lfcs.io.plans.dxf_reader import read_dxf_plan; "
            f"read_dxf_plan(sys.argv[1])")
    proc = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout == "" and proc.stderr == ""


# --- flattening properties ------------------------------------------------------------



@settings(max_examples=80, deadline=None)
@given(radius=st.floats(1e-3, 1e4), start=st.floats(-7, 7),
       sweep=st.floats(-2 * math.pi, 2 * math.pi), tol=st.floats(1e-4, 1.0))
def test_arc_points_on_arc_within_sagitta(radius, start, sweep, tol):
    pts = arc_points((1.0, -2.0, 0.5), radius, start, sweep, tol)
    assert np.abs(np.hypot(pts[:, 0] - 1, pts[:, 1] + 2) - radius).max() <= 1e-9 * max(radius, 1)
    assert np.all(pts[:, 2] == 0.5)
    end = [1 + radius * math.cos(start + sweep), -2 + radius * math.sin(start + sweep)]
    assert np.abs(pts[-1, :2] - end).max() <= 1e-9 * max(radius, 1)
    step = abs(sweep) / (len(pts) - 1)
    assert step <= MAX_ARC_STEP + 1e-12
    if len(pts) - 1 < 4096:
        assert radius * (1 - math.cos(step / 2)) <= tol * (1 + 1e-9)


@settings(max_examples=80, deadline=None)
@given(pts=st.lists(st.tuples(st.floats(-100, 100), st.floats(-100, 100)), min_size=2, max_size=6),
       bulges=st.lists(st.floats(-3, 3), min_size=6, max_size=6))
def test_bulge_arcs_keep_the_vertices(pts, bulges):
    verts = np.array([(x, y, 0.0) for x, y in pts])
    out = bulge_arcs(verts, np.array(bulges[:len(verts)]), 0.01)
    kept = [np.flatnonzero(np.all(out == v, axis=1)) for v in verts]
    assert all(len(k) for k in kept)
    assert np.all(out[0] == verts[0]) and np.all(out[-1] == verts[-1])


# --- formats --------------------------------------------------------------------------

def test_r12_and_binary_dxf(tmp_path):
    import ezdxf

    doc = ezdxf.new("R12")  # R12 has no $INSUNITS: unitless, hence --units mm
    room(doc, 4000, 3000)
    blk = doc.blocks.new("B")
    blk.add_line((0, 0), (1000, 0))
    doc.modelspace().add_blockref("B", (500, 500), dxfattribs={"rotation": 90})
    ascii_path = tmp_path / "r12.dxf"
    doc.saveas(ascii_path)
    binary_path = tmp_path / "r12-binary.dxf"
    doc.saveas(binary_path, fmt="bin")
    assert read(ascii_path).units_source == "default"
    plans = [read(ascii_path, units="mm"), read(binary_path, units="mm")]
    for plan in plans:
        assert len(plan) == 5 and plan.units == "mm"
        assert np.abs(plan.segments[-1] - [[0.5, 0.5], [0.5, 1.5]]).max() <= EXACT
    assert np.array_equal(plans[0].segments, plans[1].segments)


def test_paperspace_is_not_read(tmp_path):
    doc = new_doc()
    room(doc)
    doc.paperspace().add_line((0, 0), (100, 100))
    assert len(read(save(doc, tmp_path))) == 4


def test_layer_config_as_mapping(tmp_path):
    doc = new_doc()
    room(doc, layer="walls")
    plan = read(save(doc, tmp_path), layer_config={"layer": [{"pattern": "w*", "sigma": 0.04}]})
    assert np.all(plan.sigma == 0.04)


def test_degenerate_spline_is_skipped_and_counted(tmp_path):
    doc = new_doc()
    room(doc)
    spline = doc.modelspace().add_spline(dxfattribs={"degree": 3})
    spline.control_points = [(0, 0, 0), (1, 1, 0)]  # too few for degree 3
    plan = read(save(doc, tmp_path))
    assert len(plan) == 4
    assert plan.counts["skipped"] == {"SPLINE (invalid)": 1}


def test_non_finite_spline_is_an_input_error(tmp_path):
    doc = new_doc()
    spline = doc.modelspace().add_spline([(0, 0), (1, 1), (2, 0.5), (3, 0.123456)])
    path = tmp_path / "s.dxf"
    path.write_text(save(doc, tmp_path).read_text().replace("0.123456", "nan"))
    with pytest.raises(InputError, match=f"entity {spline.dxf.handle} \\(SPLINE\\): non-finite"):
        read(path)


def test_blocks_at_several_scales_lines_shared_arcs_refined(tmp_path):
    """A block of LINEs is walked once whatever the insert scale; one with an
    arc is flattened again at a finer tolerance when inserted bigger."""
    from lfcs.io.plans.dxf_entities import EntityWalker

    doc = new_doc()
    lines = doc.blocks.new("LINES")
    lines.add_line((0, 0), (1, 0))
    lines.add_line((1, 0), (1, 1))
    curved = doc.blocks.new("CURVED")
    curved.add_arc((0, 0), 1.0, 0, 90)
    msp = doc.modelspace()
    for k, scale in enumerate((1.0, 64.0)):
        msp.add_blockref("LINES", (10 * k, 0), dxfattribs={"xscale": scale, "yscale": scale})
        msp.add_blockref("CURVED", (10 * k, 50), dxfattribs={"xscale": scale, "yscale": scale})
    walker = EntityWalker(doc)
    prims = walker.walk(msp, 0.001)
    ends = prims.end[prims.ent == 2][:, :2]
    assert np.abs(ends - [[74, 0], [74, 64]]).max() <= EXACT  # the LINES block at scale 64
    counts = [int((prims.ent == ent).sum()) for ent in range(4)]
    assert counts[0] == counts[2] == 2
    assert counts[3] > counts[1] >= 4  # 64 times bigger: more chords for the same sagitta
    assert sum(key[0] == "CURVED" for key in walker._cache) == 2
    assert sum(key[0] == "LINES" for key in walker._cache) == 1


def test_hand_drawn_door_swings_are_left_out(tmp_path):
    """hal9k's doors, drawn in cm: single-line walls along y = 0 with 10 cm jamb ticks at
    two 90 cm doorways.  Door 1 (x 0-90): a 90 cm leaf opened 13 degrees and its swing, an
    ARC of 13 degrees about the hinge -- one chord within the 1 cm sagitta, were arcs not
    cut into two at least.  Door 2 (x 300-390): an 85 cm leaf opened 15 degrees, its swing
    drawn by eye from the far jamb, an ARC about (340, 0) of radius 50 to 27.6 degrees."""
    from lfcs.io.plans.dxf_curves import MIN_ARC_CHORDS

    doc = new_doc(insunits=5)
    msp = doc.modelspace()
    for a, b in (((-300, 0), (0, 0)), ((90, 0), (300, 0)), ((390, 0), (700, 0))):
        msp.add_line(a, b)
    for x in (0, 90, 300, 390):
        msp.add_line((x, -5), (x, 5))
    t1, t2 = math.radians(13.0), math.radians(15.0)
    msp.add_line((0, 0), (90 * math.cos(t1), 90 * math.sin(t1)))
    msp.add_arc((0, 0), 90, 0.0, 13.0)
    msp.add_line((300 + 85 * math.cos(t2), 85 * math.sin(t2)), (300, 0))
    msp.add_arc((340, 0), 50, 0.0, 27.6)
    plan = read(save(doc, tmp_path))
    assert MIN_ARC_CHORDS == 2
    assert plan.counts["doors"] == {"swings": 2, "symbol_segments": 6, "closed": 0,
                                   "cut_segments": 0, "cut_doorways": 0, "cut_m": 0.0}
    np.testing.assert_allclose(plan.doors, [[[0.0, 0.0], [0.9, 0.0]], [[3.0, 0.0], [3.9, 0.0]]],
                               atol=1e-9)
    # what is left: the walls and the ticks, nothing of the leaves or the swings
    lengths = np.sort(np.hypot(*(plan.segments[:, 1] - plan.segments[:, 0]).T))
    np.testing.assert_allclose(lengths, [0.1] * 4 + [2.1, 3.0, 3.1], atol=1e-9)
