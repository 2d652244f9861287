import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.mapping.cleanup import canonical_direction, clean_plan, merge_collinear
from lfcs.mapping.plan import Plan
from lfcs.mapping.topology import category_codes, near_pairs, snap_endpoints, vertex_ids


def test_drops_zero_length_and_short_segments():
    plan = Plan.from_segments([[[0, 0], [0, 0]], [[0, 0], [0.004, 0]], [[0, 1], [2, 1]]])
    out, rep = clean_plan(plan, min_length=0.01)
    assert out.segments.tolist() == [[[0, 1], [2, 1]]]
    assert (rep.before, rep.after, rep.dropped_short) == (3, 1, 2)


def test_merges_overlapping_touching_and_reversed_collinear():
    plan = Plan.from_segments([[[0, 0], [2, 0]], [[3, 0], [1, 0]], [[3, 0], [5, 0]],
                               [[6, 0], [7, 0]]],
                              faces=["left", "right", "left", "left"])
    out, rep = clean_plan(plan)
    assert np.allclose(out.segments, [[[0, 0], [5, 0]], [[6, 0], [7, 0]]])
    assert out.faces.tolist() == ["left", "left"] and rep.merged == 2 and rep.after == 2


def test_no_merge_across_layer_height_transparency_or_faces():
    seg = [[[0, 0], [2, 0]], [[1, 0], [3, 0]]]
    for attrs in ({"layer": ["a", "b"]}, {"z": [[0, 3], [0, 2]]},
                  {"transparent": [True, False]}, {"faces": ["left", "right"]}):
        out, rep = clean_plan(Plan.from_segments(seg, **attrs))
        assert rep.merged == 0 and len(out) == 2, attrs


def test_parallel_lines_of_a_thin_wall_are_not_merged():
    out, rep = clean_plan(Plan.from_segments([[[0, 0], [4, 0]], [[0, 0.1], [4, 0.1]]]))
    assert rep.merged == 0 and len(out) == 2


def test_merged_run_keeps_longest_members_handle_and_sigma():
    plan = Plan.from_segments([[[0, 0], [1, 0]], [[1, 0], [4, 0]]], handle=["A", "B"],
                              sigma=[0.01, 0.03])
    out, _ = merge_collinear(plan)
    assert out.handle.tolist() == ["B"] and out.sigma.tolist() == [0.03]


def test_snap_near_coincident_endpoints_to_their_mean():
    seg = np.array([[[0, 0], [4, 0]], [[4.002, 0.002], [4, 3]], [[10, 10], [11, 10]]], float)
    snapped, moved = snap_endpoints(seg, 0.005)
    assert moved == 2
    assert np.allclose(snapped[0, 1], [4.001, 0.001]) and np.allclose(snapped[1, 0], [4.001, 0.001])
    assert np.array_equal(snapped[2], seg[2])
    out, rep = clean_plan(Plan.from_segments(seg), snap_tolerance=0.005)
    assert rep.snapped_endpoints == 2


def test_snapping_chains_transitively():
    seg = np.array([[[0, 0], [1, 0]], [[1.002, 0], [1.002, 1]], [[1.004, 1e-9], [2, 1]]])
    snapped, moved = snap_endpoints(seg, 0.005)
    assert np.allclose(snapped[0, 1], snapped[2, 0]) and moved == 3


def test_short_segment_collapses_and_keeps_neighbours_connected():
    seg = [[[0, 0], [1, 0]], [[1, 0], [1.006, 0.003]], [[1.006, 0.003], [2, 1]]]
    out, rep = clean_plan(Plan.from_segments(seg), snap_tolerance=0.001, min_length=0.01)
    assert rep.dropped_short == 1 and len(out) == 2
    ends = {tuple(np.round(p, 9)) for p in out.segments.reshape(-1, 2)}
    assert len(ends) == 3  # the two kept segments share the collapsed point


def test_canonical_direction_flips_and_wraps():
    seg = np.array([[[0, 0], [1, 0]], [[1, 0], [0, 0]], [[0, 0], [1, -1e-5]], [[0, 0], [0, -1]]])
    theta, flip = canonical_direction(seg)
    assert np.allclose(theta[:3], [0, 0, -1e-5]) and np.isclose(theta[3], np.pi / 2)
    assert flip.tolist() == [False, True, False, True]


coords = st.integers(-20, 20).map(lambda v: v * 0.25)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(coords, coords), min_size=1, max_size=12))
def test_merging_collinear_pieces_preserves_covered_interval(pieces):
    seg = np.array([[[a, 1.0], [b, 1.0]] for a, b in pieces if a != b]).reshape(-1, 2, 2)
    if not len(seg):
        return
    out, rep = clean_plan(Plan.from_segments(seg))
    assert rep.before == rep.after + rep.merged + rep.dropped_short
    grid = np.arange(-5, 5.0001, 0.125)
    inside = lambda s: np.any((grid[:, None] >= s[:, :, 0].min(1) - 1e-9) & (grid[:, None] <= s[:, :, 0].max(1) + 1e-9), axis=1)
    assert np.array_equal(inside(seg), inside(out.segments))
    assert np.allclose(out.segments[:, :, 1], 1.0)
    # merged runs do not overlap each other
    lo, hi = np.sort(out.segments[:, :, 0].min(1)), out.segments[:, :, 0].max(1)
    order = np.argsort(out.segments[:, :, 0].min(1))
    assert np.all(lo[1:] > hi[order][:-1] + 1e-3 - 1e-9)


def test_vertex_ids_equal_exactly_when_coordinates_are_equal():
    pts = np.array([[1.0, 2.0], [0.0, 0.0], [1.0, 2.0], [1.0, 2.0 + 1e-12], [0.0, 0.0]])
    ids, unique = vertex_ids(pts)
    assert ids.tolist() == [1, 0, 1, 2, 0]
    assert np.array_equal(unique[ids], pts)


def test_near_pairs_known_answer():
    pts = np.array([[0, 0], [0.003, 0.004], [0.0, 0.0051], [1, 1], [1.005, 1.0]], float)
    i, j = near_pairs(pts, 0.005)
    assert sorted(map(tuple, np.sort(np.column_stack([i, j]), axis=1).tolist())) == [(0, 1), (1, 2), (3, 4)]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(-30, 30), st.integers(-30, 30)), min_size=0, max_size=40),
       st.sampled_from([0.001, 0.003, 0.01]))
def test_near_pairs_equal_brute_force(cells, radius):
    pts = np.array(cells, float).reshape(-1, 2) * 0.0017
    i, j = near_pairs(pts, radius)
    found = {tuple(sorted(p)) for p in zip(i.tolist(), j.tolist())}
    assert len(found) == len(i)  # each unordered pair once
    d = np.hypot(*(pts[:, None] - pts[None]).transpose(2, 0, 1))
    brute = {(a, b) for a in range(len(pts)) for b in range(a + 1, len(pts)) if d[a, b] <= radius}
    assert found == brute


def test_snapping_leaves_exact_duplicates_untouched():
    seg = np.array([[[0.1, 0.7], [1, 0]], [[0.1, 0.7], [0.1, 2]], [[0.1, 0.7], [3, 3]]])
    snapped, moved = snap_endpoints(seg, 0.005)
    assert moved == 0 and np.array_equal(snapped, seg)


def test_category_codes_by_first_appearance():
    codes, k = category_codes(np.array(["wall", "desk", "wall", "glass", "desk"], dtype=object))
    assert codes.tolist() == [0, 1, 0, 2, 1] and k == 3
    codes, k = category_codes([])
    assert codes.tolist() == [] and k == 0


def test_category_codes_single_value_and_mixed():
    from lfcs.mapping.topology import category_codes

    codes, k = category_codes(np.array(["auto"] * 4, dtype=object))
    assert codes.tolist() == [0, 0, 0, 0] and k == 1 and codes.dtype == np.int64
    codes, k = category_codes(np.array(["b", "a", "b", "c"], dtype=object))
    assert codes.tolist() == [0, 1, 0, 2] and k == 3
    codes, k = category_codes(np.zeros(0, dtype=object))
    assert codes.tolist() == [] and k == 0
