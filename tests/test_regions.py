import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.mapping.regions import (FREE, SEEDED, SMALL, THIN, classify_regions, locate_points,
                                  polygon_regions, region_sides)
from lfcs.mapping.topology import candidate_pairs, split_segments


def test_split_segments_at_crossings_and_near_touches():
    seg = np.array([[[0, 0], [4, 0]], [[2, -1], [2, 1]], [[3, 0.003], [3, 2]]], float)
    pieces, parent = split_segments(seg, 0.005)
    assert parent.tolist() == [0, 0, 0, 1, 1, 2]
    assert np.allclose(pieces[parent == 0][:, :, 0], [[0, 2], [2, 3], [3, 4]], atol=3e-3)
    # the near-touching end is snapped onto the cut point: noded exactly
    assert np.array_equal(pieces[5, 0], pieces[1, 1])


def test_classify_regions_thin_small_free_and_seed():
    regions = np.array([shapely.box(0, 0, 10, 0.3), shapely.box(0, 0, 1, 1),
                        shapely.box(0, 0, 5, 4), shapely.box(20, 0, 21, 1)], dtype=object)
    kinds = classify_regions(regions, [[20.5, 0.5]])
    assert kinds.tolist() == [2, 3, 0, 1]


def test_regions_sides_and_dangling_pieces():
    room = np.array([[[0, 0], [4, 0]], [[4, 0], [4, 3]], [[4, 3], [0, 3]], [[0, 3], [0, 0]],
                     [[1, 1], [2, 1]]], float)
    regions = polygon_regions(room)
    assert len(regions) == 1 and np.isclose(regions[0].area, 12.0)
    left, right = region_sides(room, regions)
    # counter-clockwise ring: the room is on the left of every wall; the dangling line inside
    assert left.tolist() == [0, 0, 0, 0, 0] and right.tolist() == [-1, -1, -1, -1, 0]
    assert locate_points(regions, [[2, 2], [5, 5]]).tolist() == [0, -1]
    assert (FREE, SEEDED, THIN, SMALL) == (0, 1, 2, 3)


def test_locate_points_holes_boundaries_and_outside():
    import shapely

    ring = shapely.Polygon([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (3, 1), (3, 3), (1, 3)]])
    hole = shapely.box(1, 1, 3, 3)
    regions = np.array([ring, hole], dtype=object)
    pts = [[0.5, 0.5], [2, 2], [5, 5], [0, 2], [3.5, 2]]
    assert locate_points(regions, pts).tolist() == [0, 1, -1, -1, 0]
    assert locate_points(regions[:0], pts).tolist() == [-1] * 5


def test_locate_points_slab_search_and_tree_query_agree(monkeypatch):
    import lfcs.mapping.regions as regions_module

    rng = np.random.default_rng(3)
    centres = rng.uniform(0, 20, (40, 2))
    discs = shapely.buffer(shapely.points(centres), 1.0, quad_segs=4)
    regions = np.array(shapely.get_parts(shapely.union_all(discs)), dtype=object)
    pts = rng.uniform(-1, 21, (500, 2))
    brute = np.full(len(pts), -1)
    for r, poly in enumerate(regions):
        brute[shapely.contains_xy(poly, pts[:, 0], pts[:, 1])] = r
    assert np.array_equal(locate_points(regions, pts), brute)
    monkeypatch.setattr(regions_module, "_MAX_SLAB_PAIRS", 0)  # force the STRtree path
    assert np.array_equal(locate_points(regions, pts), brute)
    assert (brute >= 0).any() and (brute < 0).any()


def test_region_sides_with_a_shared_vertex_table():
    from lfcs.mapping.topology import vertex_ids

    room = np.array([[[0, 0], [4, 0]], [[4, 0], [4, 3]], [[4, 3], [0, 3]], [[0, 3], [0, 0]],
                     [[1, 1], [2, 1]], [[9, 9], [9, 8]]], float)
    ids, unique = vertex_ids(room.reshape(-1, 2))
    ids = ids.reshape(-1, 2)
    sub = room[[0, 1, 2, 3, 4]]  # the table may hold more points than the pieces
    regions = polygon_regions(sub, ids[:5])
    left, right = region_sides(sub, regions, (ids[:5], unique))
    assert left.tolist() == [0, 0, 0, 0, 0] and right.tolist() == [-1, -1, -1, -1, 0]
    assert [a.tolist() for a in region_sides(sub, regions)] == [left.tolist(), right.tolist()]


def test_candidate_pairs_known_answer_touching_boxes_count():
    seg = np.array([[[0, 0], [1, 0]], [[1, 0], [1, 1]], [[3, 3], [4, 4]],
                    [[1.004, 2], [1.004, 3]]], float)
    i, j = candidate_pairs(seg, 0.0)
    assert sorted(zip(i.tolist(), j.tolist())) == [(0, 1), (1, 0)]  # touching at (1, 0)
    i, j = candidate_pairs(seg, 0.5)
    assert sorted(zip(i.tolist(), j.tolist())) == [(0, 1), (1, 0), (1, 3), (3, 1)]


def test_candidate_pairs_sweep_equals_strtree(monkeypatch):
    import lfcs.mapping.topology as regions

    rng = np.random.default_rng(7)
    monkeypatch.setattr(regions, "_SWEEP_CHUNK", 97)  # many chunks, some rows alone in one
    limit = regions.SWEEP_CANDIDATES_PER_SEGMENT
    for n in (0, 1, 2, 40, 300):
        seg = np.round(rng.uniform(0, 10, (n, 2, 2)), 1)  # rounded: ties and touching boxes
        for tol in (0.0, 0.05, 1.0):
            swept = set(zip(*(k.tolist() for k in candidate_pairs(seg, tol))))
            monkeypatch.setattr(regions, "SWEEP_CANDIDATES_PER_SEGMENT", -1)
            tree = set(zip(*(k.tolist() for k in candidate_pairs(seg, tol))))
            monkeypatch.setattr(regions, "SWEEP_CANDIDATES_PER_SEGMENT", limit)
            lo, hi = seg.min(1) - tol, seg.max(1) + tol
            brute = {(a, b) for a in range(n) for b in range(n) if a != b
                     and np.all(lo[a] <= hi[b]) and np.all(lo[b] <= hi[a])}
            assert swept == tree == brute


def _lattice_pieces(mask, flip):
    """Unit edges of a 5 x 5 vertex lattice chosen by ``mask``, some reversed by ``flip``."""
    horizontal = [((x, y), (x + 1, y)) for x in range(4) for y in range(5)]
    vertical = [((x, y), (x, y + 1)) for x in range(5) for y in range(4)]
    edges = np.array(horizontal + vertical, float)[np.asarray(mask, bool)]
    reverse = np.asarray(flip, bool)[:len(edges)]
    edges[reverse] = edges[reverse][:, ::-1]
    return edges


def _same_polygons(a, b):
    key = lambda g: g.wkb
    na, nb = sorted(shapely.normalize(a).tolist(), key=key), sorted(shapely.normalize(b).tolist(), key=key)
    return len(na) == len(nb) and all(shapely.equals_exact(x, y, 0) for x, y in zip(na, nb))


def test_polygon_regions_chains_known_answer():
    # a 2 x 1 room (its ring a chain through degree-2 vertices), a separate square
    # ring (a closed loop of degree-2 vertices), a partition wall and a dangling line
    room = [[(0, 0), (1, 0)], [(1, 0), (2, 0)], [(2, 0), (2, 1)], [(2, 1), (1, 1)],
            [(1, 1), (0, 1)], [(0, 1), (0, 0)], [(1, 0), (1, 1)], [(2, 1), (3, 2)]]
    loop = [[(5, 0), (6, 0)], [(6, 1), (6, 0)], [(6, 1), (5, 1)], [(5, 1), (5, 0)]]
    regions = polygon_regions(np.array(room + loop, float))
    assert sorted(shapely.area(regions).tolist()) == [1.0, 1.0, 1.0]
    assert _same_polygons(regions, shapely.get_parts(shapely.polygonize(
        shapely.linestrings(np.array(room[:7] + loop, float)))))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.booleans(), min_size=40, max_size=40),
       st.lists(st.booleans(), min_size=40, max_size=40))
def test_polygon_regions_equal_polygonize_of_single_pieces(mask, flip):
    pieces = _lattice_pieces(mask, flip)
    expected = shapely.get_parts(shapely.polygonize(shapely.linestrings(pieces))) if len(pieces) \
        else np.zeros(0, object)
    regions = polygon_regions(pieces)
    assert _same_polygons(regions, expected)
    for got, want in zip(region_sides(pieces, regions), region_sides(pieces, expected)):
        area = lambda side, regs: np.where(side >= 0, shapely.area(regs)[np.maximum(side, 0)]
                                           if len(regs) else 0.0, -1.0)
        assert np.array_equal(area(got, regions), area(want, expected))


def test_behind_faces_known_answers():
    from map_builders import faces, rect

    from lfcs.mapping.regions import behind_faces

    # a 1 m thick wall body: room [0, 4]^2 inside, the body's outer faces at -1 and 5
    m = faces(rect(0, 0, 4, 4), rect(-1, -1, 5, 5, inward=False))
    pts = [[2, 2], [2, -0.5], [2, -0.4], [-0.5, 2], [2, -1.5], [2, 4.9], [-0.5, -0.5], [-1.2, -1.2]]
    # room; body (equidistant, behind both); body; body; outdoors (in front of the outer
    # face); body; the body's corner (0.5 m from both outer faces); outdoors off the corner
    np.testing.assert_array_equal(behind_faces(m, pts),
                                  [False, True, True, True, False, True, True, False])
    # a single-line wall (two-sided) has no back
    thin = faces(rect(0, 0, 4, 4), two_sided=[True] * 4)
    assert not behind_faces(thin, [[2, -0.5], [2, 2]]).any()
    assert behind_faces(m.select(np.zeros(len(m), bool)), [[0, 0]]).tolist() == [False]


def test_outside_faces_tells_the_sliver_at_an_outer_corner():
    import shapely
    from map_builders import faces, polygon

    from lfcs.mapping.regions import outside_faces

    # an L of outward faces (a building seen from outdoors) and its inside, which (as a
    # closing disc leaves it) keeps a sliver in the notch's corner at (6, 6)
    walls = faces(polygon([(0, 0), (12, 0), (12, 6), (6, 6), (6, 12), (0, 12)], inward=False))
    region = shapely.union_all([shapely.box(0, 0, 12, 6), shapely.box(0, 0, 6, 12),
                                shapely.box(6, 6, 6.3, 6.3)])
    pts = [[6.1, 6.1], [6.2, 6.05], [3, 3], [5.9, 5.9], [9, 9]]
    # sliver, sliver, indoors (behind the faces: nothing seen from the front), indoors, outdoors
    # beyond the region (its nearest faces are outer too: the caller asks inside the region)
    np.testing.assert_array_equal(outside_faces(walls, pts, region),
                                  [True, True, False, False, True])
    rooms = faces(polygon([(0, 0), (12, 0), (12, 6), (6, 6), (6, 12), (0, 12)]))
    assert not outside_faces(rooms, [[3, 3], [5.9, 5.9]], region).any()  # inner faces
