"""Free space: inside the outer walls, outside wall bodies and solids; polygon and seeds."""

from __future__ import annotations

import numpy as np
import shapely
from map_builders import faces, rect

from lfcs.audit.freespace import free_space, grid_cells, solid_polygons
from lfcs.linemap import LineMap


def test_room_with_pillar_cells_inside_room_outside_pillar():
    m = faces(rect(0, 0, 6, 4), rect(2, 1, 3, 2, inward=False))
    free = free_space(m, clearance=0.1)
    assert free.source == "inside"
    cells = grid_cells(free.geometry, 0.25)
    x, y = cells.T
    assert ((x > 0) & (x < 6) & (y > 0) & (y < 4)).all()
    assert not ((x > 2) & (x < 3) & (y > 1) & (y < 2)).any()
    # every cell is at least the clearance away from every face
    lines = shapely.linestrings(np.stack([m.start, m.end], 1))
    assert shapely.distance(shapely.points(cells)[:, None], lines[None]).min() >= 0.1 - 1e-9
    # cell centres are 0.125 m from the integer-aligned faces: only the pillar's 16 go
    assert len(cells) == 24 * 16 - 4 * 4
    assert len(solid_polygons(m)) == 1


def test_thick_outer_wall_body_is_not_free():
    outer = rect(-0.3, -0.3, 5.3, 5.3, inward=False)     # outer face of the wall body
    inner = rect(0, 0, 5, 5)                              # inner face
    free = free_space(faces(outer, inner))
    cells = grid_cells(free.geometry, 0.1)
    assert free.source == "inside"
    assert ((cells > 0) & (cells < 5)).all()


def test_a_door_gap_narrower_than_door_gap_is_closed():
    # room [0,4]^2 with a 0.9 m door in its bottom wall, opening onto nothing
    starts = np.array([[0, 0], [2.45, 0], [4, 0], [4, 4], [0, 4]], float)
    ends = np.array([[1.55, 0], [4, 0], [4, 4], [0, 4], [0, 0]], float)
    normals = np.array([[0, 1], [0, 1], [-1, 0], [0, -1], [1, 0]], float)
    m = LineMap.from_faces(starts, ends, normals)
    closed = free_space(m, door_gap=1.2)
    assert closed.source == "inside"
    assert grid_cells(closed.geometry, 0.25)[:, 1].min() > 0
    # not closed at 0.5 m, but the room is bounded on most sides: still its inside only
    opened = free_space(m, door_gap=0.5)
    assert opened.source == "bounded"
    cells = grid_cells(opened.geometry, 0.25)
    assert ((cells > 0) & (cells < 4)).all()
    # closed, the 1.2 m disc from outdoors reaches 0.6 - sqrt(0.6^2 - 0.45^2) = 0.2 m past the
    # door's line: the two cells at the door's middle, 0.125 m in, are left out
    missed = set(map(tuple, cells)) - set(map(tuple, grid_cells(closed.geometry, 0.25)))
    assert missed == {(1.875, 0.125), (2.125, 0.125)}


def test_partition_drawn_as_one_line_leaves_both_sides_free_and_seeds_select():
    part = (np.array([[3.0, 0.0], [3.0, 4.0]]), np.array([[3.0, 4.0], [3.0, 0.0]]),
            np.array([[-1.0, 0.0], [1.0, 0.0]]))
    m = faces(rect(0, 0, 6, 4), part, two_sided=[False] * 4 + [True] * 2)
    both = grid_cells(free_space(m).geometry, 0.5)
    assert (both[:, 0] < 3).any() and (both[:, 0] > 3).any()
    left = free_space(m, seeds=[(1.0, 1.0)])
    assert left.source == "seeds"
    cells = grid_cells(left.geometry, 0.5)
    assert len(cells) and (cells[:, 0] < 3).all()


def test_user_polygon_and_the_inside_corner_of_an_l():
    wall = LineMap.from_faces([[0.0, 0.0], [10.0, 0.0]], [[10.0, 0.0], [10.0, 5.0]],
                              [[0.0, 1.0], [-1.0, 0.0]])
    corner = free_space(wall)  # nothing enclosed (but the corner's sliver, left out)
    assert corner.source == "bounded"
    # the walls span more than 180 deg exactly from the points below the hull's diagonal
    # (0, 0)-(10, 5): the envelope's 0.5 m squares there, minus the 0.25 m clearance
    cells = grid_cells(corner.geometry, 0.25)
    assert (cells[:, 1] < cells[:, 0] / 2 + 0.5).all()  # a square reaches 0.5 m past it
    assert (cells[:, 1] < cells[:, 0] / 2).mean() > 0.9
    assert {(5.125, 0.375), (9.625, 4.375), (1.125, 0.375)} <= set(map(tuple, cells))
    straight = free_space(wall.select(np.array([True, False])))
    assert straight.source == "convex-hull" and grid_cells(straight.geometry, 0.5).size == 0
    region = free_space(wall, polygon=[(1, 1), (3, 1), (3, 3), (1, 3)])
    assert region.source == "polygon"
    cells = grid_cells(region.geometry, 0.5)
    assert len(cells) == 16
    np.testing.assert_allclose(cells.min(axis=0), [1.25, 1.25])


def test_grid_is_aligned_so_translation_by_whole_cells_translates_cells():
    m = faces(rect(0.1, 0.2, 4.1, 3.2))
    shifted = faces(rect(0.1 + 1.5, 0.2 - 2.0, 4.1 + 1.5, 3.2 - 2.0))
    a = grid_cells(free_space(m).geometry, 0.25)
    b = grid_cells(free_space(shifted).geometry, 0.25)
    np.testing.assert_allclose(np.sort(a + (1.5, -2.0), axis=0), np.sort(b, axis=0), atol=1e-9)


def test_the_body_of_a_thick_wall_open_at_a_door_is_not_free():
    # room [0,6]x[0,4] in a 1 m thick wall whose two lines stop at a 1 m doorway (x 2-3)
    # without jamb lines: no polygon holds the body, so only the backs of its faces tell it
    inner = [((2, 0), (0, 0)), ((0, 0), (0, 4)), ((0, 4), (6, 4)), ((6, 4), (6, 0)),
             ((6, 0), (3, 0))]
    outer = [((3, -1), (7, -1)), ((7, -1), (7, 5)), ((7, 5), (-1, 5)), ((-1, 5), (-1, -1)),
             ((-1, -1), (2, -1))]
    s = np.array([a for a, _ in inner + outer], float)
    e = np.array([b for _, b in inner + outer], float)
    d = e - s
    # right of start -> end: into the room, out of the outer face
    n = np.stack([d[:, 1], -d[:, 0]], 1) / np.linalg.norm(d, axis=1)[:, None]
    m = LineMap.from_faces(s, e, n)
    free = free_space(m)
    assert free.source == "inside" and len(solid_polygons(m)) == 0
    raw = grid_cells(free.geometry, 0.1)
    in_body = lambda c: ((c[:, 0] < 0) | (c[:, 0] > 6) | (c[:, 1] < 0) | (c[:, 1] > 4)) & \
        ~((c[:, 0] > 2) & (c[:, 0] < 3) & (c[:, 1] < 0))  # noqa: E731
    assert in_body(raw).sum() > 100            # the region alone keeps the body's middle
    cells = free.cells(0.1)
    assert not in_body(cells).any()            # the cells leave it out
    assert ((cells[:, 0] > 2) & (cells[:, 0] < 3) & (cells[:, 1] < 0)).any()  # the doorway stays
    assert len(free.cells(0.1, "whole")) == len(cells)
