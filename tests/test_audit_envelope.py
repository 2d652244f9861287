"""The envelope: enclosed regions and the area bounded on most sides (open plans)."""

from __future__ import annotations

import numpy as np
import shapely
from map_builders import faces, rect

from lfcs.audit.envelope import bounded_fraction, enclosed_region, envelope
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
