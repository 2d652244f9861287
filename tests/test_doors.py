"""Door symbols: swings found by geometry, whole door blocks, closed leaves (exact geometry)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.mapping.doors import closed_leaves, door_swings, door_symbols


def _arc(center, radius, a0, a1, chords=8):
    t = np.linspace(math.radians(a0), math.radians(a1), chords + 1)
    pts = np.column_stack([center[0] + radius * np.cos(t), center[1] + radius * np.sin(t)])
    return np.stack([pts[:-1], pts[1:]], axis=1)


def _doorway(width=0.9, leaf=True, far_jamb=True, sweep=90.0):
    """A 0.2 m wall along y = 0 with a doorway x in [0, width], its door swung open to +y."""
    wall = [[[-3.0, 0.0], [0.0, 0.0]], [[-3.0, 0.2], [0.0, 0.2]], [[0.0, 0.0], [0.0, 0.2]]]
    if far_jamb:
        wall += [[[width, 0.0], [3.0, 0.0]], [[width, 0.2], [3.0, 0.2]],
                 [[width, 0.0], [width, 0.2]]]
    parts = [np.array(wall, float), _arc((0.0, 0.2), width, 0.0, sweep)]
    if leaf:
        end = (width * math.cos(math.radians(sweep)), 0.2 + width * math.sin(math.radians(sweep)))
        parts.append(np.array([[[0.0, 0.2], end]]))
    return np.concatenate(parts)


def test_a_swing_with_its_leaf_in_a_doorway_is_found_with_its_closed_leaf():
    seg = _doorway()
    swings = door_swings(seg)
    assert len(swings) == 1
    assert swings.radius[0] == pytest.approx(0.9)
    np.testing.assert_allclose(swings.center[0], [0.0, 0.2], atol=1e-9)
    np.testing.assert_allclose(swings.closed_end[0], [0.9, 0.2], atol=1e-9)
    np.testing.assert_allclose(swings.open_end[0], [0.0, 1.1], atol=1e-9)
    assert sorted(swings.segments()) == list(range(6, 15))      # 8 chords and the leaf
    np.testing.assert_allclose(closed_leaves(swings), [[[0.0, 0.2], [0.9, 0.2]]], atol=1e-9)


@pytest.mark.parametrize("case", [dict(leaf=False), dict(far_jamb=False), dict(sweep=170.0),
                                  dict(sweep=5.0)])
def test_arcs_that_are_not_door_swings_are_left(case):
    assert len(door_swings(_doorway(**case))) == 0


def test_a_partly_open_door_is_a_swing():
    """hal9k's doors: arcs of 15-30 degrees from the closed position to the leaf."""
    assert len(door_swings(_doorway(sweep=20.0))) == 1


def _off_hinge_doorway():
    """hal9k's hand-drawn doors: single-line walls along y = 0 with 0.1 m jamb ticks at a
    0.9 m doorway x in [0, 0.9]; a 0.85 m leaf from the hinge (0, 0) opened 15 degrees; its
    swing drawn by eye, an arc centred on the doorway at (0.4, 0), radius 0.5, from the far
    jamb (0.9, 0) to 27.6 degrees (2.5 cm from the leaf's tip), in two chords."""
    wall = [[[-3.0, 0.0], [0.0, 0.0]], [[0.9, 0.0], [3.9, 0.0]],
            [[0.0, -0.05], [0.0, 0.05]], [[0.9, -0.05], [0.9, 0.05]]]
    tip = [0.85 * math.cos(math.radians(15.0)), 0.85 * math.sin(math.radians(15.0))]
    return np.concatenate([np.array(wall, float), _arc((0.4, 0.0), 0.5, 0.0, 27.6, chords=2),
                           np.array([[tip, [0.0, 0.0]]])])


def test_a_swing_drawn_off_its_hinge_is_found_centred_on_the_hinge():
    seg = _off_hinge_doorway()
    swings = door_swings(seg)
    assert len(swings) == 1
    np.testing.assert_allclose(swings.center[0], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(swings.closed_end[0], [0.9, 0.0], atol=1e-12)
    np.testing.assert_allclose(swings.open_end[0], [0.4 + 0.5 * math.cos(math.radians(27.6)),
                                                    0.5 * math.sin(math.radians(27.6))],
                               atol=1e-12)
    assert swings.radius[0] == pytest.approx(0.9)
    assert sorted(swings.segments()) == [4, 5, 6]             # two chords and the leaf
    np.testing.assert_allclose(closed_leaves(swings), [[[0.0, 0.0], [0.9, 0.0]]], atol=1e-12)
    no_jamb = seg[[0, 2, 4, 5, 6]]                            # no wall at the far jamb
    assert len(door_swings(no_jamb)) == 0


def test_a_rounded_corner_is_no_swing():
    """A 0.8 m table with corners rounded at r = 0.1 m (90 degree arcs, 0.6 m edges): each
    corner arc has an edge from one of its ends, as a leaf would, but bends far too tight."""
    edges, arcs = [], []
    for k in range(4):
        c, s = math.cos(k * math.pi / 2), math.sin(k * math.pi / 2)
        rot = np.array([[c, -s], [s, c]])
        edges.append((rot @ np.array([[-0.3, -0.4], [0.3, -0.4]]).T).T)
        arcs.append(_arc(rot @ [0.3, -0.3], 0.1, -90 + 90 * k, 90 * k, chords=4))
    seg = np.concatenate([np.stack(edges)] + arcs)
    assert len(door_swings(seg)) == 0


def test_a_line_across_the_doorway_is_part_of_the_symbol():
    seg = np.concatenate([_doorway(), [[[0.0, 0.2], [0.9, 0.2]]]])
    swings = door_swings(seg)
    assert len(swings) == 1 and swings.across[0] == len(seg) - 1


def test_a_door_block_is_a_symbol_whole_and_a_floor_block_is_not():
    seg = _doorway()
    frame = np.array([[[0.0, 0.2], [0.04, 0.2]], [[0.04, 0.2], [0.04, 1.1]]])  # leaf thickness
    seg = np.concatenate([seg, frame])
    group = np.full(len(seg), -1)
    group[6:] = 7                                        # arc, leaf and frame: one INSERT
    symbol, swings = door_symbols(seg, group, np.zeros(len(seg), bool))
    assert symbol.tolist() == [False] * 6 + [True] * (len(seg) - 6) and len(swings) == 1
    group[:] = 7                                         # a block holding the whole floor
    symbol, _ = door_symbols(seg, group, np.zeros(len(seg), bool))
    assert symbol[6:15].all() and not symbol[:6].any() and not symbol[15:].any()


def test_everything_on_a_door_layer_is_a_symbol():
    seg = _doorway(leaf=False)
    door_layer = np.zeros(len(seg), bool)
    door_layer[6:] = True
    symbol, swings = door_symbols(seg, np.full(len(seg), -1), door_layer)
    assert symbol.tolist() == door_layer.tolist() and len(swings) == 0


@settings(max_examples=40, deadline=None)
@given(st.floats(-50, 50), st.floats(-50, 50), st.floats(0, 2 * math.pi),
       st.floats(0.7, 1.2), st.booleans())
def test_swings_move_with_the_plan(dx, dy, theta, width, mirror):
    """Found wherever the door is, however turned or mirrored, same width and closed end."""
    seg = _doorway(width=width)
    if mirror:
        seg = seg * [-1.0, 1.0]
    c, s = math.cos(theta), math.sin(theta)
    moved = seg @ np.array([[c, s], [-s, c]]) + [dx, dy]
    swings = door_swings(moved)
    assert len(swings) == 1
    assert swings.radius[0] == pytest.approx(width, rel=1e-6)
    closed = np.array([-width if mirror else width, 0.2]) @ np.array([[c, s], [-s, c]]) + [dx, dy]
    np.testing.assert_allclose(swings.closed_end[0], closed, atol=1e-6)


def test_apply_doors_leaves_symbols_out_and_closes_on_request():
    from lfcs.mapping.doors import CLOSED_DOOR_Z, apply_doors
    from lfcs.mapping.plan import Plan

    seg = _doorway()
    layer = np.array(["walls"] * 6 + ["doors"] * (len(seg) - 6), dtype=object)
    plan = Plan.from_segments(seg, layer=layer)
    group, none = np.full(len(seg), -1), np.zeros(len(seg), bool)
    opened = apply_doors(plan, group, none)
    assert len(opened) == 6 and set(opened.layer) == {"walls"}
    np.testing.assert_allclose(opened.doors, [[[0.0, 0.2], [0.9, 0.2]]], atol=1e-9)
    assert opened.counts["doors"] == {"swings": 1, "symbol_segments": 9, "closed": 0,
                                      "cut_segments": 0, "cut_doorways": 0, "cut_m": 0.0}
    shut = apply_doors(plan, group, none, "closed")
    assert len(shut) == 7 and shut.layer[-1] == "doors"
    np.testing.assert_allclose(shut.segments[-1], [[0.0, 0.2], [0.9, 0.2]], atol=1e-9)
    assert tuple(shut.z[-1]) == CLOSED_DOOR_Z and not shut.transparent[-1]
    kept = np.arange(len(seg)) < 6                       # the doors layer deselected
    assert len(apply_doors(plan, group, none, "closed", keep=kept)) == 6


def test_a_segments_plan_with_a_doors_layer(tmp_path):
    import json

    from lfcs.io.plans.segments_json import read_segments_json
    from lfcs.mapping.layers import LayerConfig
    from lfcs.mapping.plan import PlanReadOptions

    seg = _doorway(leaf=False)
    layers = ["walls"] * 6 + ["A-DOOR"] * (len(seg) - 6)
    doc = {"segments": [{"start": s[0].tolist(), "end": s[1].tolist(), "layer": name}
                        for s, name in zip(seg, layers)]}
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(doc))
    assert len(read_segments_json(path)) == len(seg)      # an arc without a leaf: not a door
    config = LayerConfig.model_validate({"layer": [{"pattern": "a-door", "role": "doors"}]})
    plan = read_segments_json(path, PlanReadOptions(layer_config=config))
    assert len(plan) == 6 and plan.counts["doors"]["symbol_segments"] == len(seg) - 6
