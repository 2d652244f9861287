"""Wall lines drawn through a found doorway are cut over its opening (exact geometry)."""

import math

import numpy as np
import pytest

from conftest import ROOT, run_cli
from dxf_builders import new_doc, save
from lfcs.mapping.doors import ON_LINE, PARALLEL_DEG, WALL_OFFSET, cut_segments, doorway_cuts


def _door_plan(tmp_path, through=True, name="plan.dxf"):
    """A single-line wall along y = 0 (metres) with a 0.9 m doorway x in [0, 0.9]: 0.1 m
    jamb ticks, a leaf from the hinge (0, 0) swung open to (0, 0.9), its quarter arc.
    ``through``: the wall is one line from x -3 to 3.9 (drawn through the doorway, as
    hal9k's), else two that stop at the jambs."""
    doc = new_doc(insunits=6)
    msp = doc.modelspace()
    walls = [((-3, 0), (3.9, 0))] if through else [((-3, 0), (0, 0)), ((0.9, 0), (3.9, 0))]
    for a, b in walls:
        msp.add_line(a, b)
    for x in (0.0, 0.9):
        msp.add_line((x, -0.05), (x, 0.05))
    msp.add_line((0, 0), (0, 0.9))
    msp.add_arc((0, 0), 0.9, 0.0, 90.0)
    return save(doc, tmp_path, name)


def _read(path, doors="open"):
    from lfcs.io.plans.dxf_reader import read_dxf_plan
    from lfcs.mapping.plan import PlanReadOptions

    return read_dxf_plan(path, PlanReadOptions(doors=doors))


def _sorted(seg):
    return sorted(np.round(seg, 9).tolist())


TICKS = [[[0.0, -0.05], [0.0, 0.05]], [[0.9, -0.05], [0.9, 0.05]]]


def test_a_wall_line_through_a_door_swing_is_cut_exactly_over_the_opening(tmp_path):
    plan = _read(_door_plan(tmp_path))
    np.testing.assert_allclose(plan.doors, [[[0.0, 0.0], [0.9, 0.0]]], atol=1e-12)
    assert _sorted(plan.segments) == _sorted([[[-3.0, 0.0], [0.0, 0.0]],
                                              [[0.9, 0.0], [3.9, 0.0]], *TICKS])
    cut = {k: plan.counts["doors"][k] for k in ("cut_segments", "cut_doorways")}
    assert cut == {"cut_segments": 1, "cut_doorways": 1}
    assert plan.counts["doors"]["cut_m"] == pytest.approx(0.9, abs=1e-12)


def test_a_wall_that_stops_at_the_jambs_is_untouched(tmp_path):
    plan = _read(_door_plan(tmp_path, through=False))
    assert len(plan.doors) == 1
    assert _sorted(plan.segments) == _sorted([[[-3.0, 0.0], [0.0, 0.0]],
                                              [[0.9, 0.0], [3.9, 0.0]], *TICKS])
    assert plan.counts["doors"]["cut_segments"] == 0 and plan.counts["doors"]["cut_m"] == 0.0


def test_doors_closed_keeps_the_doorway_closed(tmp_path):
    plan = _read(_door_plan(tmp_path), doors="closed")
    assert _sorted(plan.segments) == _sorted([[[-3.0, 0.0], [3.9, 0.0]], *TICKS,
                                              [[0.0, 0.0], [0.9, 0.0]]])  # + the closed leaf
    assert "cut_segments" not in plan.counts["doors"]


def test_both_faces_of_a_double_line_wall_drawn_through_are_cut():
    """A 0.2 m wall (faces y = 0 and 0.2) drawn through a doorway x in [0, 0.9] whose
    closed leaf lies on its face y = 0.2: both faces cut, the end caps kept."""
    wall = np.array([[[-3.0, 0.0], [3.0, 0.0]], [[3.0, 0.2], [-3.0, 0.2]],
                     [[-3.0, 0.0], [-3.0, 0.2]], [[3.0, 0.0], [3.0, 0.2]]])
    leaf = np.array([[[0.0, 0.2], [0.9, 0.2]]])
    seg, door, lo, hi = doorway_cuts(wall, leaf)
    assert seg.tolist() == [0, 1] and door.tolist() == [0, 0]
    pieces, parent, removed = cut_segments(wall, seg, lo, hi)
    assert parent.tolist() == [0, 0, 1, 1, 2, 3] and removed == pytest.approx(1.8)
    np.testing.assert_allclose(pieces[:4], [[[-3.0, 0.0], [0.0, 0.0]], [[0.9, 0.0], [3.0, 0.0]],
                                            [[3.0, 0.2], [0.9, 0.2]], [[0.0, 0.2], [-3.0, 0.2]]],
                               atol=1e-12)
    assert np.array_equal(pieces[4:], wall[2:])  # not cut: the same bits


def test_a_double_door_on_one_line_is_cut_once_over_both_leaves():
    """Its leaves 1 cm apart: the sliver of wall between them goes too."""
    wall = np.array([[[-3.0, 0.0], [3.0, 0.0]]])
    leaves = np.array([[[-0.8, 0.0], [-0.005, 0.0]], [[0.8, 0.0], [0.005, 0.0]]])
    seg, door, lo, hi = doorway_cuts(wall, leaves)
    assert door.tolist() == [0, 1]
    assert len(cut_segments(wall, seg, lo, hi)[0]) == 3                  # with the sliver
    pieces, parent, removed = cut_segments(wall, seg, lo, hi, shortest=ON_LINE)
    np.testing.assert_allclose(pieces, [[[-3.0, 0.0], [-0.8, 0.0]], [[0.8, 0.0], [3.0, 0.0]]],
                               atol=1e-12)
    assert removed == pytest.approx(1.6)


@pytest.mark.parametrize("leaf, why", [
    ([[0.0, ON_LINE + 0.05], [0.9, ON_LINE + 0.05]], "a leaf beside the wall, not in it"),
    ([[0.0, 0.0], [0.9 * math.cos(math.radians(PARALLEL_DEG + 2)),
                   0.9 * math.sin(math.radians(PARALLEL_DEG + 2))]], "not parallel"),
    ([[2.5, 0.0], [3.4, 0.0]], "the wall stops in the doorway"),
    ([[3.0, 0.0], [3.9, 0.0]], "the wall stops at the hinge"),
])
def test_lines_that_do_not_run_across_the_opening_are_kept(leaf, why):
    wall = np.array([[[-3.0, 0.0], [3.0, 0.0]]])
    assert len(doorway_cuts(wall, np.array([leaf]))[0]) == 0, why


def test_a_leaf_within_the_tolerances_still_cuts():
    """The hinge and far jamb a little off a single-line wall (hal9k's doors drawn by hand)."""
    wall = np.array([[[-3.0, 0.0], [3.0, 0.0]]])
    leaf = np.array([[[0.0, 0.8 * ON_LINE], [0.9, 0.4 * ON_LINE]]])  # off by 4 and 2 cm
    assert math.degrees(math.atan2(0.4 * ON_LINE, 0.9)) < PARALLEL_DEG and WALL_OFFSET > ON_LINE
    seg, door, lo, hi = doorway_cuts(wall, leaf)
    np.testing.assert_allclose([lo[0] * 6 - 3, hi[0] * 6 - 3], [0.0, 0.9], atol=1e-12)


def test_convert_says_what_it_cut_and_the_grid_is_free_in_the_doorway(tmp_path):
    import yaml
    from PIL import Image

    plan = _door_plan(tmp_path)
    pixels = {}
    for doors in ("open", "closed"):
        out, grid = tmp_path / f"{doors}.json", tmp_path / f"{doors}.yaml"
        result = run_cli("convert", plan, "--doors", doors, "-o", out)
        assert result.code == 0, result
        said = "1 wall segment(s) drawn through 1 doorway(s) cut there (0.90 m) (doorways open)"
        assert (said in result.err) == (doors == "open"), result
        assert run_cli("export-grid", out, "--height", "1.0", "--resolution", "0.05",
                       "--outside", "free", "-o", grid, "-q").code == 0
        meta = yaml.safe_load(grid.read_text())
        image = np.array(Image.open(grid.with_suffix(".pgm")))
        col = int((0.45 - meta["origin"][0]) / 0.05)
        row = image.shape[0] - 1 - int((0.0 - meta["origin"][1]) / 0.05)
        pixels[doors] = image[row - 1:row + 2, col - 1:col + 2]
    assert (pixels["open"] == 254).all() and (pixels["closed"] == 0).any()


#: hal9k-hackerspace: the wall lines cut through its 14 doorways (docs/plans-gallery.md).
HAL9K_CUT = {"cut_segments": 8, "cut_doorways": 14}


@pytest.mark.realdata
def test_every_doorway_of_hal9k_is_open(shared):
    import shapely

    from lfcs.io.plans.dxf_reader import read_dxf_plan
    from lfcs.mapping.convert import plan_to_linemap
    from lfcs.mapping.layers import read_layer_config
    from lfcs.mapping.plan import PlanReadOptions

    config = read_layer_config(ROOT / "docs" / "plans-gallery" / "hal9k-hackerspace.toml")
    crossed = {}
    for doors in ("open", "closed"):
        plan = read_dxf_plan(shared("dxf/hal9k-hackerspace.dxf"),
                             PlanReadOptions(layer_config=config, doors=doors))
        at2 = plan_to_linemap(plan)[0].at_height(2.0)
        faces = shapely.linestrings(np.stack([at2.start, at2.end], axis=1))
        leaf = plan.doors
        inner = leaf[:, None, 0] + (leaf[:, 1] - leaf[:, 0])[:, None] * [[0.1], [0.9]]
        near = shapely.dwithin(shapely.linestrings(inner)[:, None], faces[None], 0.01)
        crossed[doors] = int(near.any(axis=1).sum())
    assert len(plan.doors) == 14 and crossed == {"open": 0, "closed": 14}
    opened = read_dxf_plan(shared("dxf/hal9k-hackerspace.dxf"), PlanReadOptions(layer_config=config))
    assert {k: opened.counts["doors"][k] for k in HAL9K_CUT} == HAL9K_CUT
