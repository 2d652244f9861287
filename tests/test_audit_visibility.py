"""Exact visibility: occlusion by a pillar, glass, facing sides, range, crossings."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from map_builders import faces, polygon

from lfcs.audit.visibility import occluder_pieces, visible_portions
from lfcs.linemap import LineMap

ROOM = polygon([(0, 0), (4, 0), (4, 4), (0, 4)])
PILLAR = polygon([(2, 2), (2.5, 2), (2.5, 2.5), (2, 2.5)], inward=False)


def portions_by_line(linemap, cell, max_range=20.0, **kw):
    v = visible_portions(linemap, [cell], max_range, **kw)
    a, b = v.endpoints([cell])
    out = {}
    for line, p, q in zip(v.line, a, b):
        out.setdefault(int(line), []).append((p, q))
    return out


def assert_segment(got, expected):
    got = np.asarray(got)
    exp = np.asarray(expected, float)
    if not np.allclose(got, exp, atol=1e-9):
        np.testing.assert_allclose(got[::-1], exp, atol=1e-9)


def test_pillar_occludes_the_walls_behind_it_exactly():
    m = faces(ROOM, PILLAR)
    seen = portions_by_line(m, (1.0, 1.0))
    # Wall x = 4 is hidden above y = 3 (ray through the pillar corner (2.5, 2)).
    assert len(seen[1]) == 1
    assert_segment(seen[1][0], [(4, 0), (4, 3)])
    # Wall y = 4 is hidden right of x = 3 (ray through the corner (2, 2.5)).
    assert_segment(seen[2][0], [(3, 4), (0, 4)])
    # Walls y = 0 and x = 0 are seen whole.
    assert_segment(seen[0][0], [(0, 0), (4, 0)])
    assert_segment(seen[3][0], [(0, 4), (0, 0)])
    # Pillar: the two faces turned to the cell, whole; the two others not at all.
    assert_segment(seen[4][0], [(2.5, 2), (2, 2)])
    assert_segment(seen[7][0], [(2, 2), (2, 2.5)])
    assert 5 not in seen and 6 not in seen


def test_glass_wall_is_seen_through_and_does_not_return():
    glass = (np.array([[3.0, 0.0]]), np.array([[3.0, 4.0]]), np.array([[-1.0, 0.0]]))
    opaque = faces(ROOM, glass)
    clear = faces(ROOM, glass, transparent=[False] * 4 + [True])
    behind_opaque = portions_by_line(opaque, (1.0, 2.0))
    behind_glass = portions_by_line(clear, (1.0, 2.0))
    assert 1 not in behind_opaque and 4 in behind_opaque
    assert 4 not in behind_glass
    assert_segment(behind_glass[1][0], [(4, 0), (4, 4)])


def test_back_sides_are_not_seen_but_occlude():
    # A lone one-sided wall facing +y: from below it is not seen, yet it hides the wall beyond.
    lone = (np.array([[-1.0, 1.0]]), np.array([[1.0, 1.0]]), np.array([[0.0, -1.0]]))
    far = (np.array([[-5.0, 3.0]]), np.array([[5.0, 3.0]]), np.array([[0.0, -1.0]]))
    m = faces(lone, far)
    below = portions_by_line(m, (0.0, 0.0))
    assert 0 in below
    above = portions_by_line(m, (0.0, 2.0))
    assert 0 not in above                      # back side of the lone face
    front_only = portions_by_line(m, (0.0, 0.5), occlusion="front")
    assert 0 in front_only
    # from y = 0 the far wall is hidden behind the lone wall between x = -3 and 3
    far_parts = sorted(sorted(p[0] for p in seg) for seg in below[1])
    np.testing.assert_allclose(far_parts, [[-5.0, -3.0], [3.0, 5.0]], atol=1e-9)


def test_range_clips_the_visible_portion_on_the_range_circle():
    wall = (np.array([[-10.0, 3.0]]), np.array([[10.0, 3.0]]), np.array([[0.0, -1.0]]))
    seen = portions_by_line(faces(wall), (0.0, 0.0), max_range=5.0)
    assert_segment(seen[0][0], [(4.0, 3.0), (-4.0, 3.0)])


def test_a_wall_split_across_the_rear_bearing_is_one_portion():
    wall = (np.array([[-1.0, -3.0]]), np.array([[-1.0, 3.0]]), np.array([[1.0, 0.0]]))
    v = visible_portions(faces(wall), [(0.0, 0.0)], 20.0)
    assert len(v) == 1
    assert v.phi_end[0] > np.pi > v.phi_start[0]


def test_crossing_walls_are_noded():
    a = (np.array([[0.0, 0.0]]), np.array([[4.0, 4.0]]), np.array([[np.sqrt(.5), -np.sqrt(.5)]]))
    b = (np.array([[0.0, 4.0]]), np.array([[4.0, 0.0]]), np.array([[-np.sqrt(.5), -np.sqrt(.5)]]))
    pieces = occluder_pieces(faces(a, b))
    assert len(pieces) == 4
    np.testing.assert_allclose(np.sort(pieces.end[:, 0]), [2.0, 2.0, 4.0, 4.0])


def ray_nearest(linemap, cell, bearings):
    """Brute force: nearest opaque face along each ray, its distance, every face's rho_f."""
    opaque = linemap.select(~linemap.transparent)
    d = np.stack([np.cos(bearings), np.sin(bearings)], -1)[:, None]
    p = (opaque.start - cell)[None]
    e = (opaque.end - opaque.start)[None]
    den = d[..., 0] * e[..., 1] - d[..., 1] * e[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (p[..., 0] * e[..., 1] - p[..., 1] * e[..., 0]) / den
        u = (p[..., 0] * d[..., 1] - p[..., 1] * d[..., 0]) / den
    hit = (np.abs(den) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
    t = np.where(hit, t, np.inf)
    rho_f = opaque.rho - cell @ np.stack([np.cos(opaque.alpha), np.sin(opaque.alpha)])
    k = (t * np.where(rho_f > 0, 1.0, 1.0 + 1e-9)).argmin(axis=1)   # a front face wins a tie
    return np.where(np.isfinite(t.min(axis=1)), k, -1), t.min(axis=1), rho_f


segment = st.tuples(*(st.floats(-5, 5, allow_nan=False) for _ in range(4)))


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.lists(segment, min_size=1, max_size=12), st.floats(-4, 4), st.floats(-4, 4),
       st.booleans())
def test_visible_portions_agree_with_brute_force_rays(segs, cx, cy, flip):
    s = np.array(segs, float).reshape(-1, 4)
    start, end = s[:, :2], s[:, 2:]
    length = np.hypot(*(end - start).T)
    keep = length > 0.05
    if not keep.any():
        return
    start, end = start[keep], end[keep]
    d = end - start
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    m = LineMap.from_faces(start, end, -n if flip else n)
    cell = np.array([cx, cy])
    if shapely.distance(shapely.points(cell), shapely.linestrings(
            np.stack([start, end], 1))).min() < 1e-3:
        return  # a sensor touching a face is outside the model
    v = visible_portions(m, [cell], 50.0)
    bearings = np.linspace(-np.pi, np.pi, 1441)[:-1] + 1e-4
    nearest, depth, rho_f = ray_nearest(m, cell, bearings)
    got = np.full(bearings.size, np.inf)
    for rho, alpha, a, b in zip(v.rho_f, v.alpha, v.phi_start, v.phi_end):
        for shift in (0.0, 2 * np.pi):
            inside = (bearings + shift >= a) & (bearings + shift < b)
            assert np.isinf(got[inside]).all(), "portions overlap"
            got[inside] = rho / np.cos(bearings[inside] - alpha)
    seen = (nearest >= 0) & (rho_f[np.maximum(nearest, 0)] > 1e-9)
    expected = np.where(seen, depth, np.inf)
    # the seen face at each ray is the nearest one, at its distance
    same = np.isclose(got, expected, rtol=1e-7) | (np.isinf(got) & np.isinf(expected))
    # rays through an endpoint or along a face are measure-zero ties: allow a few
    assert np.mean(~same) < 0.01


@settings(max_examples=20, deadline=None, derandomize=True)
@given(st.floats(-np.pi, np.pi), st.floats(-20, 20), st.floats(-20, 20))
def test_rigid_motion_moves_the_portions(angle, tx, ty):
    m = faces(ROOM, PILLAR)
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    move = lambda p: p @ rot.T + (tx, ty)
    moved = LineMap.from_faces(move(m.start), move(m.end), m.normal @ rot.T)
    cells = np.array([[1.0, 1.0], [3.0, 3.0], [0.5, 3.5]])
    v0 = visible_portions(m, cells, 20.0)
    v1 = visible_portions(moved, move(cells), 20.0)
    assert sorted(zip(v0.cell, v0.line)) == sorted(zip(v1.cell, v1.line))
    a0, b0 = v0.endpoints(cells)
    a1, b1 = v1.endpoints(move(cells))
    o0 = np.lexsort((v0.line, v0.cell))
    o1 = np.lexsort((v1.line, v1.cell))
    np.testing.assert_allclose(move(a0[o0]), a1[o1], atol=1e-7)
    np.testing.assert_allclose(move(b0[o0]), b1[o1], atol=1e-7)
    np.testing.assert_allclose(v0.rho_f[o0], v1.rho_f[o1], atol=1e-9)


def test_height_filter_is_applied_through_at_height():
    low = faces(PILLAR, z=np.tile([0.0, 1.0], (4, 1)))
    room = faces(ROOM)
    m = LineMap.concatenate([room, low])
    high = portions_by_line(m.at_height(2.0), (1.0, 1.0))
    assert_segment(high[1][0], [(4, 0), (4, 4)])
    lowplane = portions_by_line(m.at_height(0.5), (1.0, 1.0))
    assert_segment(lowplane[1][0], [(4, 0), (4, 3)])


def test_cells_far_from_everything_see_nothing():
    v = visible_portions(faces(ROOM), [(100.0, 100.0)], 10.0)
    assert len(v) == 0


@pytest.mark.parametrize("occlusion", ["all", "front"])
def test_twin_faces_of_a_single_line_wall(occlusion):
    # A partition drawn as one line: two faces, flagged two_sided.
    part = (np.array([[2.0, 0.0], [2.0, 4.0]]), np.array([[2.0, 4.0], [2.0, 0.0]]),
            np.array([[-1.0, 0.0], [1.0, 0.0]]))
    m = faces(ROOM, part, two_sided=[False] * 4 + [True, True])
    left = portions_by_line(m, (1.0, 2.0), occlusion=occlusion)
    right = portions_by_line(m, (3.0, 2.0), occlusion=occlusion)
    assert 4 in left and 5 not in left and 1 not in left
    assert 5 in right and 4 not in right and 3 not in right


def test_rho_f_is_lines_to_frame_rho_of_the_cell():
    from lfcs.geometry import lines_to_frame

    m = faces(ROOM, PILLAR)
    cells = np.array([[1.0, 1.0], [3.0, 3.0], [0.5, 3.5]])
    v = visible_portions(m, cells, 20.0)
    for c, line, rho_f in zip(v.cell, v.line, v.rho_f):
        expected, _ = lines_to_frame(m.rho[[line]], m.alpha[[line]], (*cells[c], 0.3))
        assert rho_f == pytest.approx(expected[0], abs=1e-12)
        assert expected[0] > 0      # only faces turned to the cell are seen
