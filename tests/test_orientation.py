import numpy as np
import pytest

from lfcs.mapping.orientation import height_bands, orient_plan
from lfcs.mapping.plan import Plan


def ring(x0, y0, x1, y1):
    return [[[x0, y0], [x1, y0]], [[x1, y0], [x1, y1]], [[x1, y1], [x0, y1]], [[x0, y1], [x0, y0]]]


def circle(cx, cy, r, n=16):
    a = np.linspace(0, 2 * np.pi, n + 1)
    p = np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])
    return np.stack([p[:-1], p[1:]], 1)


def normals_outward(faces, centre):
    mid = 0.5 * (faces.start + faces.end)
    return np.einsum("ij,ij->i", faces.normal, mid - np.asarray(centre)) > 0


def left_normal(f):
    d = f.end - f.start
    return np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(d[:, 0], d[:, 1])[:, None]


def test_single_line_room_is_two_sided():
    faces, rep = orient_plan(Plan.from_segments(ring(0, 0, 4, 3)))
    assert len(faces) == 8 and faces.two_sided.all() and rep.faces["two-sided"] == 8
    out = normals_outward(faces, (2, 1.5))
    assert out.sum() == 4  # each wall line: one face into the room, one out
    assert np.allclose(faces.normal, left_normal(faces))


def test_double_line_wall_is_a_thin_solid_with_outward_faces():
    faces, rep = orient_plan(Plan.from_segments(ring(0, 0, 10, 0.2)))
    assert len(faces) == 4 and not faces.two_sided.any()
    assert normals_outward(faces, (5, 0.1)).all()
    assert rep.faces["solid-boundary"] == 4 and rep.regions["thin"] == 1
    assert np.isclose(rep.lengths["solid-boundary"], 20.4)


def test_column_circle_is_a_small_solid():
    faces, rep = orient_plan(Plan.from_segments(circle(3, 4, 0.25)))
    assert len(faces) == 16 and normals_outward(faces, (3, 4)).all()
    assert rep.regions["small"] == 1


def test_room_inside_double_line_outer_walls():
    seg = ring(0, 0, 10, 8) + ring(0.3, 0.3, 9.7, 7.7) + circle(5, 4, 0.2).tolist()
    faces, rep = orient_plan(Plan.from_segments(seg))
    assert len(faces) == 8 + 16 and not faces.two_sided.any()
    parent = faces.parent
    outer, inner, column = parent < 4, (parent >= 4) & (parent < 8), parent >= 8
    assert normals_outward(faces, (5, 4))[outer].all()          # away from the wall: outside
    assert not normals_outward(faces, (5, 4))[inner].any()      # into the room
    assert normals_outward(faces, (5, 4))[column].all()         # away from the column
    assert rep.regions == {"free": 1, "seeded": 0, "thin": 1, "small": 1}


def test_single_line_wall_inside_room_is_two_sided_and_split_at_t_junction():
    seg = ring(0, 0, 6, 4) + [[[3, 0], [3, 4]]]
    faces, rep = orient_plan(Plan.from_segments(seg))
    # bottom and top lines are split at x=3 but re-joined (same result both sides)
    assert len(faces) == 2 * 5 and faces.two_sided.all()


def test_small_room_needs_a_seed():
    seg = ring(0, 0, 1.6, 1.6) + ring(0.2, 0.2, 1.4, 1.4)
    faces, rep = orient_plan(Plan.from_segments(seg))
    assert len(faces) == 4 and rep.inside_solid == 4  # the 1.2 x 1.2 m room looks solid
    faces, rep = orient_plan(Plan.from_segments(seg), seeds=[[0.8, 0.8]])
    assert len(faces) == 8 and rep.faces["seed"] == 4 and rep.regions["seeded"] == 1
    inner = faces.parent >= 4
    assert not normals_outward(faces, (0.8, 0.8))[inner].any()
    plan = Plan.from_segments(seg, seeds=np.array([[0.8, 0.8]]))
    assert orient_plan(plan)[1].faces["seed"] == 4  # seeds carried by the plan


def test_given_faces_are_kept():
    plan = Plan.from_segments([[[0, 0], [2, 0]], [[0, 1], [2, 1]], [[0, 2], [2, 2]]],
                              faces=["left", "right", "both"])
    faces, rep = orient_plan(plan)
    assert rep.faces["given"] == 4
    by_parent = {p: faces.normal[faces.parent == p].tolist() for p in range(3)}
    assert by_parent[0] == [[0, 1]] and by_parent[1] == [[0, -1]]
    assert sorted(by_parent[2]) == [[0, -1], [0, 1]]
    assert faces.two_sided.tolist() == [False, False, True, True] or \
        faces.two_sided[faces.parent == 2].all()


def test_desk_against_wall_hides_wall_face_only_at_desk_height():
    walls = ring(0, 0, 10, 0.2)
    desk = ring(2, 0.2, 3.6, 0.6)  # the wall + desk blob stays thin (0.6 m)
    z = [[0, 3]] * 4 + [[0, 0.75]] * 4
    plan = Plan.from_segments(walls + desk, z=z, layer=["w"] * 4 + ["d"] * 4)
    faces, rep = orient_plan(plan, scope="all")
    assert rep.bands == 2
    top = faces.parent == 2  # wall line y = 0.2 faces +y
    spans = sorted((round(min(s[0], e[0]), 6), round(max(s[0], e[0]), 6), z0, z1)
                   for s, e, (z0, z1) in zip(faces.start[top], faces.end[top], faces.z[top]))
    assert spans == [(0.0, 2.0, 0.0, 3.0), (2.0, 3.6, 0.75, 3.0), (3.6, 10.0, 0.0, 3.0)]
    faces_layer, _ = orient_plan(plan)  # per-layer regions: the wall face is kept whole
    assert np.count_nonzero(faces_layer.parent == 2) == 1


def test_height_bands():
    z = np.array([[0, 3], [0, 0.75], [-np.inf, np.inf], [0, 3]])
    bands = height_bands(z)
    assert [(lo, hi) for lo, hi, _ in bands] == [(-np.inf, 0), (0, 0.75), (0.75, 3), (3, np.inf)]
    assert bands[1][2].tolist() == [True, True, True, True]
    assert bands[2][2].tolist() == [True, False, True, True]


def test_bad_scope():
    with pytest.raises(ValueError, match="scope"):
        orient_plan(Plan.from_segments(ring(0, 0, 1, 1)), scope="room")


def test_unclosed_double_line_wall_faces_away_from_its_partner():
    seg = [[[0, 0], [5, 0]], [[5, 0.2], [0, 0.2]]]
    faces, rep = orient_plan(Plan.from_segments(seg))
    assert len(faces) == 2 and rep.faces["parallel-pair"] == 2 and not faces.two_sided.any()
    by_parent = {int(p): n.tolist() for p, n in zip(faces.parent, faces.normal)}
    assert by_parent == {0: [0, -1], 1: [0, 1]}
    three = seg + [[[0, 0.1], [5, 0.1]]]
    faces, rep = orient_plan(Plan.from_segments(three))
    assert sorted(faces.parent.tolist()) == [0, 1] and rep.inside_solid == 1
    wide = [[[0, 0], [5, 0]], [[5, 2.0], [0, 2.0]]]  # a corridor, not a wall
    faces, _ = orient_plan(Plan.from_segments(wide))
    assert len(faces) == 4 and faces.two_sided.all()
    off, _ = orient_plan(Plan.from_segments(seg), max_pair_gap=0)
    assert len(off) == 4


from hypothesis import given, settings
from hypothesis import strategies as st


@settings(max_examples=40, deadline=None)
@given(st.floats(0.05, 0.5), st.floats(3.0, 20.0), st.floats(-np.pi, np.pi),
       st.floats(-50, 50), st.floats(-50, 50))
def test_any_thin_wall_faces_outwards(width, length, angle, x, y):
    c, s = np.cos(angle), np.sin(angle)
    local = np.array(ring(0, 0, length, width), float)
    seg = local @ np.array([[c, s], [-s, c]]) + [x, y]
    faces, rep = orient_plan(Plan.from_segments(seg))
    centre = np.array([x, y]) + np.array([[c, s], [-s, c]]).T @ [length / 2, width / 2]
    assert len(faces) == 4 and not faces.two_sided.any()
    assert normals_outward(faces, centre).all()
    assert np.allclose(faces.normal, left_normal(faces))


@settings(max_examples=30, deadline=None)
@given(st.floats(2.0, 15.0), st.floats(2.0, 15.0), st.floats(-20, 20), st.floats(-20, 20))
def test_any_single_line_room_gives_both_faces_of_each_wall(w, h, x, y):
    faces, rep = orient_plan(Plan.from_segments(ring(x, y, x + w, y + h)))
    assert len(faces) == 8 and faces.two_sided.all()
    out = normals_outward(faces, (x + w / 2, y + h / 2))
    assert out.sum() == 4 and np.isclose(rep.lengths["two-sided"], 4 * (w + h))


def test_zero_height_segments_keep_their_faces():
    plan = Plan.from_segments([[[0, 0], [1, 0]], [[0, 1], [1, 1]]], z=[[1, 1], [0, 2]])
    faces, rep = orient_plan(plan)
    assert sorted(map(tuple, faces.z.tolist())) == [(0, 2), (0, 2), (1, 1), (1, 1)]
    faces, _ = orient_plan(Plan.from_segments([[[0, 0], [1, 0]]], z=[[1, 1]]))
    assert len(faces) == 2 and faces.z.tolist() == [[1, 1], [1, 1]]
    bands = height_bands(np.array([[1, 1], [0, 2]], float))
    assert [(lo, hi) for lo, hi, _ in bands] == [(0, 1), (1, 1), (1, 2)]
    assert [a.tolist() for _, _, a in bands] == [[False, True], [True, True], [False, True]]


def test_rule_names_match_string_conversion_of_the_names():
    from lfcs.mapping.orientation import _RULE_NAMES, _rule_names

    names = np.array(_RULE_NAMES, dtype=object)
    for codes in ([], [5], [2, 2], [1, 5, 3], list(range(6)) * 3):
        got, want = _rule_names(codes), names[np.asarray(codes, int)].astype(str)
        assert got.dtype == want.dtype and got.tolist() == want.tolist()
    assert _rule_names([5, 2]).tolist() == ["given", "seed"]
