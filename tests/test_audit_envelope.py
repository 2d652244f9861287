"""The envelope: enclosed regions and the area bounded on most sides (open plans)."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from map_builders import faces, rect

from lfcs.audit.envelope import bounded_fraction, building_region, enclosed_region, envelope
from lfcs.linemap import LineMap


def _walls(segments):
    s = np.array([a for a, _ in segments], float)
    e = np.array([b for _, b in segments], float)
    d = e - s
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.linalg.norm(d, axis=1)[:, None]
    return LineMap.from_faces(s, e, n)


def test_bounded_fraction_known_answers():
    room = faces(rect(0, 0, 4, 4))
    np.testing.assert_allclose(bounded_fraction(room, [[2, 2], [0.5, 3.5]], 100.0), 1.0)
    wall = _walls([((-1.0, 0.0), (1.0, 0.0))])
    # a 2 m wall 1 m away spans 90 deg: a quarter of the bearings
    np.testing.assert_allclose(bounded_fraction(wall, [[0.0, 1.0]], 100.0), 0.25)
    # out of reach: nothing
    np.testing.assert_allclose(bounded_fraction(wall, [[0.0, 1.0]], 0.5), 0.0)


def test_bounded_fraction_wraps_through_pi():
    # a wall to the left of the point spans bearings through +-pi
    wall = _walls([((-1.0, -1.0), (-1.0, 1.0))])
    np.testing.assert_allclose(bounded_fraction(wall, [[0.0, 0.0]], 100.0), 0.25)


def test_outside_of_a_convex_building_is_not_in_the_envelope():
    room = faces(rect(0, 0, 6, 4))
    outside = [[-0.3, 2.0], [3.0, -0.3], [6.3, 4.3]]
    assert (bounded_fraction(room, outside, 100.0) < 0.5).all()
    env = envelope(room, door_gap=0.0)
    assert abs(shapely.area(env) - 24.0) < 1e-6


def test_open_plan_between_free_standing_walls_is_enveloped():
    # four free-standing walls around a 10 x 10 m square, 2 m gaps at the corners: not closed
    # at a 1.2 m door gap, bounded on most sides inside
    walls = _walls([((1, 0), (9, 0)), ((10, 1), (10, 9)), ((9, 10), (1, 10)), ((0, 9), (0, 1))])
    assert enclosed_region(walls, 1.2) is None
    env = envelope(walls, door_gap=1.2)
    assert shapely.contains_xy(env, 5.0, 5.0) and shapely.contains_xy(env, 1.5, 8.5)
    assert not shapely.contains_xy(env, 5.0, -1.0)
    assert 80.0 < shapely.area(env) <= 100.0


def _ray_fraction(linemap, point, reach, n=7200):
    """Brute force: the fraction of n bearings whose ray meets a face within reach."""
    phi = (np.arange(n) + 0.5) * 2 * np.pi / n
    d = np.stack([np.cos(phi), np.sin(phi)], 1)[:, None, :]            # (n, 1, 2)
    a, b = linemap.start[None] - point, linemap.end[None] - point       # (1, M, 2)
    e = b - a
    den = d[..., 0] * e[..., 1] - d[..., 1] * e[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (a[..., 0] * e[..., 1] - a[..., 1] * e[..., 0]) / den        # along the ray
        u = (a[..., 0] * d[..., 1] - a[..., 1] * d[..., 0]) / den        # along the face
    hit = (t > 0) & (t <= reach) & (u >= 0) & (u <= 1)
    return hit.any(axis=1).mean()


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-5, 5, allow_nan=False)] * 4), min_size=1, max_size=8),
       st.tuples(st.floats(-3, 3), st.floats(-3, 3)), st.floats(1.0, 12.0))
def test_bounded_fraction_matches_ray_casting(segments, point, reach):
    segs = [((x0, y0), (x1, y1)) for x0, y0, x1, y1 in segments if np.hypot(x1 - x0, y1 - y0) > 0.05]
    assume(segs)
    walls = _walls(segs)
    p = np.array(point, float)
    dist = shapely.distance(shapely.points(p), shapely.linestrings(
        np.stack([walls.start, walls.end], 1)))
    assume(dist.min() > 0.05)  # not on a face
    exact = bounded_fraction(walls, p[None], reach)[0]
    assert abs(exact - _ray_fraction(walls, p, reach)) < 2 * len(segs) / 7200 + 1e-9


def _outline(vertices, door=None):
    """Faces of a closed outline (free inside), with an optional ``(k, a, b)`` door: edge k
    open between the fractions a and b of its length."""
    from map_builders import polygon

    s, e, n = polygon(vertices)
    if door is None:
        return LineMap.from_faces(s, e, n)
    k, a, b = door
    d = e[k] - s[k]
    starts = np.concatenate([s[:k], [s[k], s[k] + b * d], s[k + 1:]])
    ends = np.concatenate([e[:k], [s[k] + a * d, e[k]], e[k + 1:]])
    normals = np.concatenate([n[:k], [n[k], n[k]], n[k + 1:]])
    return LineMap.from_faces(starts, ends, normals)


L_SHAPE = [(0, 0), (10, 0), (10, 5), (5, 5), (5, 10), (0, 10)]  # 75 m2, notch [5,10]^2


def test_the_notch_of_an_l_is_outdoors_and_a_door_is_closed():
    # a 1 m door in the bottom wall (x 4.5-5.5): closed at the 2.5 m default
    building = _outline(L_SHAPE, door=(0, 0.45, 0.55))
    region, source = building_region(building)
    assert source == "inside"
    assert not shapely.contains_xy(region, 7.5, 7.5)          # the notch
    assert not shapely.contains_xy(region, 5.0, -0.2)         # outside the door
    assert shapely.contains_xy(region, 2.0, 8.0) and shapely.contains_xy(region, 8.0, 2.0)
    # the 2.5 m disc reaches at most 1.25 - sqrt(1.25^2 - 0.5^2) = 0.104 m past the door's
    # line, and leaves a sliver of at most (1 - pi/4) 1.25^2 = 0.34 m2 in the notch's corner
    assert shapely.contains_xy(region, 5.0, 0.105) and not shapely.contains_xy(region, 5.0, 0.0)
    assert 75.0 - 0.2 < shapely.area(region) < 75.0 + 0.34
    # the old rule (walls on most sides) took the notch in: outdoors=True keeps it
    with_outdoors, source = building_region(building, outdoors=True)
    assert source == "envelope" and shapely.contains_xy(with_outdoors, 6.0, 6.0)


def test_a_court_open_wider_than_the_door_gap_is_outdoors():
    # a U: two 4 m wings around a 6 m court, open at the top
    u = [(0, 0), (14, 0), (14, 10), (10, 10), (10, 4), (4, 4), (4, 10), (0, 10)]
    region, _ = building_region(_outline(u))
    assert not shapely.contains_xy(region, 7.0, 7.0)
    assert 104.0 - 0.2 < shapely.area(region) < 104.0 + 2 * 0.34 + 0.1  # two corner slivers
    # closing the court's mouth down to 2 m (a gate): the court is enclosed, hence inside
    gate = LineMap.from_faces([[4.0, 10.0], [8.0, 10.0]], [[6.0, 10.0], [10.0, 10.0]],
                              [[0.0, -1.0], [0.0, -1.0]])
    closed, _ = building_region(LineMap.concatenate([_outline(u), gate]))
    assert shapely.contains_xy(closed, 7.0, 7.0)


def test_nothing_enclosed_falls_back_to_the_bounded_region():
    walls = _walls([((1, 0), (9, 0)), ((10, 1), (10, 9)), ((9, 10), (1, 10)), ((0, 9), (0, 1))])
    region, source = building_region(walls, door_gap=1.2)
    assert source == "bounded" and shapely.contains_xy(region, 5.0, 5.0)
    region, source = building_region(walls)  # the 1.4 m corner gaps close at 2.5 m
    assert source == "inside" and 95.0 < shapely.area(region) < 100.0  # minus the disc's bites
