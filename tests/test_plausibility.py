"""Unit plausibility: known answers on synthetic buildings, real plans."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.io.plans.dxf_curves import arc_points
from lfcs.mapping.plan import Plan
from lfcs.mapping.plausibility import (UNITS, check_units, door_swing_radii, flattened_arcs,
                                       parallel_gaps, wall_thickness)


def chords(vertices):
    v = np.asarray(vertices)[:, :2]
    return np.stack([v[:-1], v[1:]], axis=1)


def building(thickness=0.2, door=0.9, width=10.0, depth=8.0, sagitta=0.01):
    """A rectangular room with double-line walls and one door swing (metres)."""
    segs = []
    for off in (0.0, thickness):
        x0, y0, x1, y1 = -off, -off, width + off, depth + off
        corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        segs += [[a, b] for a, b in zip(corners, corners[1:] + corners[:1])]
    hinge = np.array([2.0, 0.0])
    segs.append([hinge, hinge + [0, door]])                      # the leaf, open 90 deg
    arc = arc_points((*hinge, 0.0), door, math.pi / 2, -math.pi / 2, sagitta)
    return np.concatenate([np.array(segs, float), chords(arc)])


def plan_of(segments, units="m", scale=1.0, source="$INSUNITS"):
    return Plan.from_segments(segments, units=units, scale=scale, units_source=source)


def test_parallel_gaps_known_answer():
    segs = np.array([[[0, 0], [4, 0]], [[0.5, 0.3], [3.5, 0.3]],   # parallel, 0.3 apart
                     [[5, 0], [9, 0]],                            # collinear with the first
                     [[20, 0], [24, 0.0]], [[30, 0.3], [34, 0.3]]])  # no overlap
    gaps = parallel_gaps(segs)
    assert gaps[:2] == pytest.approx([0.3, 0.3], abs=1e-12)
    assert np.isnan(gaps[2:]).all()


def test_wall_thickness_of_double_walls():
    thickness, pairs = wall_thickness(building(thickness=0.2))
    assert thickness == pytest.approx(0.2, abs=1e-12) and pairs >= 8
    assert wall_thickness(building()[:4])[0] is None  # single lines: not measurable


def test_flattened_arcs_recover_the_arc():
    arc = arc_points((1.0, 2.0, 0.0), 0.75, 0.3, 2.0, 0.001)
    line = np.array([[[5, 5], [6, 5]]], float)
    center, radius, sweep, ends = flattened_arcs(np.concatenate([line, chords(arc), line]))
    assert center == pytest.approx(np.array([[1.0, 2.0]]), abs=1e-9)
    assert radius == pytest.approx([0.75], abs=1e-9)
    assert sweep == pytest.approx([2.0], abs=1e-9)
    assert ends[0] == pytest.approx(arc[[0, -1], :2], abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(cx=st.floats(-1e3, 1e3), cy=st.floats(-1e3, 1e3), radius=st.floats(0.05, 50),
       start=st.floats(-math.pi, math.pi), sweep=st.floats(0.5, 2 * math.pi),
       sign=st.sampled_from([-1, 1]))
def test_flattened_arcs_property(cx, cy, radius, start, sweep, sign):
    arc = arc_points((cx, cy, 0.0), radius, start, sign * sweep, radius / 200)
    center, r, sw, _ = flattened_arcs(chords(arc))
    assert len(r) == 1
    assert r[0] == pytest.approx(radius, rel=1e-6)
    assert sw[0] == pytest.approx(sweep, rel=1e-6)
    assert np.hypot(*(center[0] - (cx, cy))) <= 1e-6 * max(radius, 1.0) + 1e-9 * 1e3


def test_door_swing_needs_a_leaf():
    segs = building(door=0.9)
    assert door_swing_radii(segs) == pytest.approx([0.9], abs=1e-9)
    without_leaf = np.delete(segs, 8, axis=0)
    assert len(door_swing_radii(without_leaf)) == 0


def test_metre_building_is_plausible():
    report = check_units(plan_of(building()))
    assert report.plausible and report.likely_unit == "m"
    assert report.wall_thickness == pytest.approx(0.2, abs=1e-12)
    assert report.door_width == pytest.approx(0.9, abs=1e-9)
    assert report.size == pytest.approx((10.4, 8.4), abs=1e-12)
    expected = np.array([[-0.2, -0.2], [10.2, 8.2]])
    assert np.array(report.extents) == pytest.approx(expected, abs=1e-12)
    assert report.scores["m"] == 3 and "plausible building" in report.messages[-1]


@pytest.mark.parametrize("unit", ["cm", "mm", "in", "ft"])
def test_mislabelled_unit_is_named(unit):
    drawing = building() / UNITS[unit]       # the same building drawn in `unit` ...
    report = check_units(plan_of(drawing))   # ... read as metres
    assert not report.plausible
    assert report.likely_unit == unit
    assert f"use --units {unit}" in report.messages[-1]
    honest = check_units(plan_of(drawing * UNITS[unit], units=unit, scale=UNITS[unit]))
    assert honest.plausible and honest.likely_unit == unit


def test_extents_alone_decide_when_nothing_else_is_measurable():
    room = np.array([[[0, 0], [12, 0]], [[12, 0], [12, 9]]], float)
    report = check_units(plan_of(room))
    assert report.plausible and report.wall_thickness is None and report.door_width is None
    assert "not measurable" in report.messages[1] and "not measurable" in report.messages[2]
    tiny = check_units(plan_of(room / 1000))
    assert not tiny.plausible


def test_empty_plan_is_not_judged_plausible():
    report = check_units(plan_of(np.zeros((0, 2, 2))))
    assert not report.plausible and report.likely_unit is None


# --- real plans -----------------------------------------------------------------------

def _read(path, units=None):
    from lfcs.io.plans.dxf_reader import read_dxf_plan
    from lfcs.mapping.plan import PlanReadOptions

    return read_dxf_plan(path, PlanReadOptions(units=units))


@pytest.mark.realdata
@pytest.mark.parametrize("rel", ["dxf/ceco-house.dxf", "dxf/barcelona-pavilion.dxf"])
def test_real_metre_plans_are_plausible(shared, rel):
    report = check_units(_read(shared(rel)))
    assert report.plausible and report.likely_unit == "m"
    assert 0.1 <= report.wall_thickness <= 0.3 and 0.8 <= report.door_width <= 1.05


@pytest.mark.realdata
def test_hal9k_centimetres_are_what_it_declares(shared):
    path = shared("dxf/hal9k-hackerspace.dxf")
    report = check_units(_read(path))
    assert report.plausible and report.likely_unit == "cm"
    # fourteen doors of 0.62-1.01 m (the reader's door swings, their symbols left out)
    assert report.doors == 14 and 0.7 <= report.door_width <= 0.8
    assert report.wall_thickness is None  # walls are single lines: thickness not measurable
    wrong = check_units(_read(path, units="m"))
    assert not wrong.plausible and wrong.likely_unit == "cm"
    assert wrong.doors == report.doors  # the same doors read 100 times too large


def test_door_swing_radii_equal_a_brute_force_search():
    rng = np.random.default_rng(11)
    for _ in range(20):
        segs, leaves = [], []
        for _ in range(rng.integers(0, 5)):
            c, r = rng.uniform(0, 10, 2), rng.uniform(0.5, 1.2)
            ang = rng.uniform(0, 6) + np.linspace(0, np.pi / 2, rng.integers(2, 8) + 1)
            pts = c + r * np.c_[np.cos(ang), np.sin(ang)]
            segs += [[pts[i], pts[i + 1]] for i in range(len(pts) - 1)]
            if rng.random() < 0.7:
                end = pts[0] if rng.random() < 0.5 else pts[-1]
                leaves.append([c + rng.normal(0, 0.05, 2), end])
        noise = list(rng.uniform(0, 10, (5, 2, 2)))
        seg = np.array(segs + leaves + noise, float).reshape(-1, 2, 2)
        center, radius, sweep, ends = flattened_arcs(seg)
        want = []
        for c, r, s, e in zip(center, radius, sweep, ends):
            reach = 0.1 * r
            hinge = [np.hypot(*(seg[:, k] - c).T) <= reach for k in (0, 1)]
            other = np.concatenate([seg[hinge[0], 1], seg[hinge[1], 0]])
            near = np.minimum(np.hypot(*(other - e[0]).T), np.hypot(*(other - e[1]).T)) <= reach
            if np.radians(10) <= s <= np.radians(120) and near.any():
                want.append(r)
        assert door_swing_radii(seg).tolist() == want
