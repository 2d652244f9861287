"""Known-answer tests of lfcs.mapping.mesh_section: sections of boxes, coincident faces."""

import numpy as np

from lfcs.mapping.mesh_section import (band_levels, cancel_coincident, outline_rectangle,
                                       section_triangles, union_outline)


def box(x0, y0, z0, x1, y1, z1):
    """Closed box as 12 triangles, counter-clockwise seen from outside."""
    v = np.array([[x, y, z] for z in (z0, z1) for y in (y0, y1) for x in (x0, x1)], float)
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    tri = [[v[a], v[b], v[c]] for a, b, c, d in quads] + \
          [[v[a], v[c], v[d]] for a, b, c, d in quads]
    return np.array(tri)


def free_left(seg, inside):
    d = seg[:, 1] - seg[:, 0]
    left = np.stack([-d[:, 1], d[:, 0]], axis=1)
    mid = seg.mean(axis=1)
    return np.einsum("ij,ij->i", left, inside - mid) < 0  # the solid is on the right


def test_box_section_is_its_outline_with_free_space_outside():
    seg, idx = section_triangles(box(0, 0, 0, 4, 0.2, 3), 1.0)
    assert np.isclose(np.hypot(*(seg[:, 1] - seg[:, 0]).T).sum(), 2 * (4 + 0.2))
    assert free_left(seg, np.array([2.0, 0.1])).all()
    assert len(section_triangles(box(0, 0, 0, 4, 0.2, 3), 3.5)[0]) == 0


def test_abutting_walls_lose_their_shared_faces():
    a = section_triangles(box(0, 0, 0, 4, 0.2, 3), 1.0)[0]
    b = section_triangles(box(4, 0, 0, 8, 0.2, 3), 1.0)[0]
    seg, _ = cancel_coincident(np.concatenate([a, b]))
    lengths = np.hypot(*(seg[:, 1] - seg[:, 0]).T)
    assert len(seg) == 4 and np.isclose(lengths.sum(), 2 * (8 + 0.2))


def test_partition_ending_on_a_wall_splits_its_face():
    outer = section_triangles(box(0, 0, 0, 10, 0.2, 3), 1.0)[0]
    part = section_triangles(box(4.9, 0.2, 0, 5.1, 3, 3), 1.0)[0]
    seg, lab = cancel_coincident(np.concatenate([outer, part]),
                                 np.array(["o"] * len(outer) + ["p"] * len(part), object))
    lengths = np.hypot(*(seg[:, 1] - seg[:, 0]).T)
    # outer 2 x 10 + 2 x 0.2, minus 0.2 behind the partition; partition 2 x 2.8 + one end
    assert np.isclose(lengths.sum(), 20.4 - 0.2 + 5.6 + 0.2)
    assert len(seg) == 8 and set(lab) == {"o", "p"}  # outer: 5 (inner face split), partition: 3


def test_band_levels_are_distinct_and_bounded():
    lv = band_levels([0.0, 0.9, 0.9004, 2.1, 5.0, -1.0], 0.0, 3.0)
    assert np.allclose(lv, [0.0, 0.9, 2.1, 3.0])


def test_outline_rectangle_is_clockwise_around_the_pieces():
    pieces = section_triangles(box(1, 1, 0, 3, 1.1, 2), 1.0)[0]
    rect = outline_rectangle(pieces)
    assert len(rect) == 4 and free_left(rect, np.array([2.0, 1.05])).all()
    assert np.isclose(np.hypot(*(rect[:, 1] - rect[:, 0]).T).sum(), 2 * (2 + 0.1))


def test_union_outline_is_what_the_coincident_faces_leave():
    # an L corner (5 x 0.2 and 0.2 x 3 abutting) and a T partition ending on the long wall
    # a 0.3 mm slit: outline 2 * (5 + 3.2) + 2 * 1 = 18.4 m; each box's own outline: 19.2 m
    boxes = [box(0, 0, 0, 5, 0.2, 3), box(0, 0.2, 0, 0.2, 3.2, 3), box(2, 0.2003, 0, 2.2, 1.2, 3)]
    sections = [section_triangles(b, 1.0)[0] for b in boxes]
    raw = sum(np.hypot(*(s[:, 1] - s[:, 0]).T).sum() for s in sections)
    assert np.isclose(raw, 10.4 + 6.4 + 2.4, atol=2e-3)
    outline = union_outline(sections).boundary.length
    faces, _ = cancel_coincident(np.concatenate(sections))
    assert np.isclose(outline, 2 * (5 + 3.2) + 2 * 1.0, atol=2e-3)
    assert np.isclose(np.hypot(*(faces[:, 1] - faces[:, 0]).T).sum(), outline, atol=2e-3)


def test_outline_rectangle_of_staggered_panes_is_not_tilted():
    # two sliding panes 0.9 m wide in planes 9 cm apart (a glazed sliding door)
    pieces = np.concatenate([section_triangles(box(0, 0, 0, 0.9, 0.02, 2), 1.0)[0],
                             section_triangles(box(0.9, 0.09, 0, 1.8, 0.11, 2), 1.0)[0]])
    rect = outline_rectangle(pieces)
    assert len(rect) == 4 and free_left(rect, np.array([0.9, 0.05])).all()
    d = rect[:, 1] - rect[:, 0]
    assert np.allclose(np.minimum(np.abs(d[:, 0]), np.abs(d[:, 1])), 0, atol=1e-9)  # axis-aligned
    assert np.isclose(np.hypot(*d.T).sum(), 2 * (1.8 + 0.11))
