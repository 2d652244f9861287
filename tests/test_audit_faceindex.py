"""The face index of the audit: indexed results equal the unindexed computation, exact
range queries, bounded blocks, and plans far from the coordinate origin."""

from __future__ import annotations

import numpy as np
import pytest
from map_builders import faces, rect

import lfcs.audit.visibility as visibility
from lfcs.audit import SensorModel, audit
from lfcs.audit.distribute import audit_cells
from lfcs.audit.faceindex import AllFaces, FaceIndex, make_index
from lfcs.audit.visibility import cell_blocks, occluder_pieces, visible_portions
from lfcs.linemap import LineMap
from lfcs.simulation.floors import multiwing_floor

FLOOR = multiwing_floor(48.0, 40.0, depth=12.0, seed=3)
SENSOR = SensorModel(height=1.0, max_range=10.0)


def _grid(x0, y0, x1, y1, step):
    g = np.stack(np.meshgrid(np.arange(x0, x1, step), np.arange(y0, y1, step)), -1)
    return g.reshape(-1, 2)


#: Cells inside walls too (every case of visibility), off the corners' exact bearings (a
#: corner exactly on a beam's bearing would make one beam more or less a rounding matter).
CELLS = _grid(0.7137, 0.9291, 48.0, 40.0, 1.3)


def _sorted(v):
    order = np.lexsort((v.phi_start, v.line, v.cell))
    return v.take(order)


def test_indexed_portions_equal_the_unindexed_computation():
    plane = FLOOR.at_height(1.0)
    a = _sorted(visible_portions(plane, CELLS, 10.0))
    b = _sorted(visible_portions(plane, CELLS, 10.0, index="all"))
    assert len(a) > 10 * len(CELLS)
    np.testing.assert_array_equal(a.cell, b.cell)
    np.testing.assert_array_equal(a.line, b.line)
    for k in ("phi_start", "phi_end", "rho_f", "alpha"):
        np.testing.assert_allclose(getattr(a, k), getattr(b, k), rtol=0, atol=1e-9)


def test_indexed_audit_equals_the_unindexed_audit():
    plane = FLOOR.at_height(1.0)
    cells = CELLS[::3]
    a = audit_cells(plane, cells, SENSOR)
    b = audit_cells(plane, cells, SENSOR, index="all")
    np.testing.assert_array_equal(a.klass, b.klass)
    np.testing.assert_array_equal(a.n_lines, b.n_lines)
    scale = np.abs(b.information).max()
    np.testing.assert_allclose(a.information, b.information, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_allclose(a.posterior, b.posterior, rtol=1e-9, atol=1e-15)


def test_a_face_within_range_off_the_diagonal_is_a_candidate():
    # A short face 9.95 m from the block's corner at 11.25 deg: outside the 16-gon that
    # approximates the corner's range circle, inside the circle.
    angle = np.deg2rad(11.25)
    foot = np.array([1.0, 1.0]) + 9.95 * np.array([np.cos(angle), np.sin(angle)])
    tangent = 0.01 * np.array([-np.sin(angle), np.cos(angle)])
    start, end = (foot - tangent)[None], (foot + tangent)[None]
    box, face = FaceIndex(start, end).near_boxes([[0.0, 0.0]], [[1.0, 1.0]], 10.0)
    assert box.tolist() == [0] and face.tolist() == [0]
    assert FaceIndex(start, end).near_boxes([[0.0, 0.0]], [[1.0, 1.0]], 9.9)[0].size == 0
    wall = LineMap.from_faces(start, end, -np.array([[np.cos(angle), np.sin(angle)]]))
    seen = visible_portions(wall, [[1.0, 1.0], [0.0, 0.0]], 10.0)
    assert seen.cell.tolist() == [0]


def test_the_reference_index_gives_every_face_to_every_box():
    box, face = AllFaces(np.zeros((3, 2)), np.ones((3, 2))).near_boxes(np.zeros((2, 2)),
                                                                        np.ones((2, 2)), 1.0)
    assert list(zip(box, face)) == [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]
    with pytest.raises(ValueError, match="index must be one of"):
        make_index("grid?", np.zeros((1, 2)), np.ones((1, 2)))


def test_blocks_are_bounded_by_the_range_and_cover_every_cell_once():
    cells = _grid(0.5, 0.5, 48.0, 40.0, 2.0)   # coarse cells: 128 of them would span 22 m
    pieces = occluder_pieces(FLOOR.at_height(1.0))
    blocks = cell_blocks(cells, pieces, 10.0)
    members = np.concatenate([m for m, _ in blocks])
    assert sorted(members.tolist()) == list(range(len(cells)))
    for m, cand in blocks:
        assert np.ptp(cells[m], axis=0).max() <= 5.0
        d = _distance_to_segments(cells[m], pieces.start, pieces.end).min(axis=0)
        assert set(np.flatnonzero(d <= 10.0)) <= set(cand.tolist())


def _distance_to_segments(points, start, end):
    d = end - start
    t = np.einsum("pk,sk->ps", points, d) - np.einsum("sk,sk->s", start, d)
    t = np.clip(t / np.einsum("sk,sk->s", d, d), 0.0, 1.0)
    foot = start[None] + t[..., None] * d[None]
    return np.hypot(*(foot - points[:, None]).transpose(2, 0, 1))


def test_slices_of_a_block_give_the_same_portions(monkeypatch):
    plane = FLOOR.at_height(1.0)
    whole = _sorted(visible_portions(plane, CELLS[:200], 10.0))
    monkeypatch.setattr(visibility, "BLOCK_ENTRIES", 500)    # a few cells per slice
    sliced = _sorted(visible_portions(plane, CELLS[:200], 10.0))
    np.testing.assert_array_equal(whole.cell, sliced.cell)
    np.testing.assert_array_equal(whole.line, sliced.line)
    np.testing.assert_array_equal(whole.phi_end, sliced.phi_end)


@pytest.mark.parametrize("origin", [(1.2e4, 1.2e4), (1.17e4, -6.1e3)])
def test_a_plan_far_from_the_origin_audits_the_same(origin):
    # 1.2e7 mm and the real plans' 11.7e6 / -6.1e6 mm, in metres
    far = multiwing_floor(48.0, 40.0, depth=12.0, seed=3, origin=origin)
    cells = CELLS[::3]
    near = audit_cells(FLOOR.at_height(1.0), cells, SENSOR)
    moved = audit_cells(far.at_height(1.0), cells + origin, SENSOR)
    assert np.isfinite(moved.posterior).all() and np.isfinite(moved.information).all()
    np.testing.assert_array_equal(near.klass, moved.klass)
    np.testing.assert_array_equal(near.n_lines, moved.n_lines)
    np.testing.assert_allclose(moved.posterior, near.posterior, rtol=1e-6, atol=1e-12)


def test_the_default_audit_far_from_the_origin_is_finite_and_the_same():
    room = faces(rect(0.0, 0.0, 9.0, 6.0), rect(3.0, 2.0, 3.5, 2.5, inward=False))
    shift = np.array([1.2e4, -6.1e3])
    moved = LineMap.from_faces(room.start + shift, room.end + shift, room.normal)
    a = audit(room, SENSOR, resolution=0.5)
    b = audit(moved, SENSOR, resolution=0.5)
    np.testing.assert_allclose(b.cells - shift, a.cells, atol=1e-6)
    np.testing.assert_array_equal(a.klass, b.klass)
    summary = b.report()["summary"]
    assert np.isfinite(b.results.posterior).all()
    assert summary["cells"] == len(a.cells)
