"""The compiled crowd: cross-sections, the distance field, entering and leaving by the doors."""

import numpy as np
import pytest

from lfcs.linemap import LineMap
from lfcs.simulation.simple import polygon_faces, room_map
from lfcs.simulation.people import Crowd, cross_section
from lfcs.simulation.world import make_world


def door_room():
    """A 10 x 8 m room with a 1.2 m door gap in its bottom wall (x 4.4-5.6)."""
    s, e, n = polygon_faces([(0, 0), (10, 0), (10, 8), (0, 8)])
    return LineMap.from_faces(np.vstack([[0, 0], [5.6, 0], s[1:]]),
                              np.vstack([[4.4, 0], [10, 0], e[1:]]), np.vstack([n[:1], n]))


@pytest.mark.parametrize("height", [0.2, 0.8, 1.2, 1.45, 1.6, 1.8])
def test_kernel_cross_section_is_the_numpy_one(height):
    rng = np.random.default_rng(5)
    world = make_world(room_map(12, 9))
    crowd = Crowd(world, 25, rng)
    for _ in range(20):
        crowd.step(0.05)
    c, r = crowd.at_height(height)
    c2, r2 = cross_section(height, crowd.positions, crowd.headings, crowd.statures, crowd.phases)
    assert np.array_equal(r, r2) and np.allclose(c, c2, rtol=0, atol=1e-12)


def test_distance_field_is_a_lower_bound_and_buckets_are_exact():
    from lfcs.kernels.crowd import distance_bound, obstacle_distance

    rng = np.random.default_rng(3)
    world = make_world(room_map(12, 9), clutter=6, rng=rng)
    w = world.walk
    pts = rng.uniform((-0.5, -0.5), (12.5, 9.5), (3000, 2))
    exact = world.distance_to_obstacles(pts)
    bound = np.array([distance_bound(x, y, w.field, w.fgrid) for x, y in pts])
    bucket = np.array([obstacle_distance(x, y, w.obs_start, w.obs_end, w.grid, w.cell_start,
                                         w.cell_items, w.reach) for x, y in pts])
    assert (bound <= exact + 1e-12).all()
    assert np.allclose(bucket, np.minimum(exact, w.reach), rtol=0, atol=1e-12)
    assert (bound > np.minimum(exact, w.reach) - 0.075).all()  # and tight: 2 half-diagonals


def test_entrances_are_the_door_gap_or_else_the_whole_boundary():
    doors = make_world(door_room()).walk
    assert doors.doors and len(doors.entrances) >= 1
    assert (np.abs(doors.entrances[:, 0] - 5.0) < 0.6).all()
    # in the doorway, a clearance inside the building's inside (whose boundary the 2.5 m
    # door-closing disc rounds a little into the doorway: 0.56-0.60 m, was 0.45 m with the
    # outer-wall line as the boundary)
    assert ((doors.entrances[:, 1] > 0.4) & (doors.entrances[:, 1] < 0.7)).all()
    closed = make_world(room_map(10, 8, pillars=())).walk
    assert not closed.doors and len(closed.entrances) > 50
    e = closed.entrances
    edge = np.minimum.reduce([e[:, 0], 10 - e[:, 0], e[:, 1], 8 - e[:, 1]])
    assert np.allclose(edge, 0.45, atol=0.06)


def test_people_enter_and_leave_by_the_door_and_the_count_stays():
    world = make_world(door_room())
    crowd = Crowd(world, 12, np.random.default_rng(2))
    door = world.walk.entrances
    entered = 0
    for _ in range(3000):
        ids, pos = crowd.ids.copy(), crowd.positions.copy()
        leaving = crowd.leaving.copy()
        crowd.step(0.05)
        for i in np.flatnonzero(crowd.ids != ids):
            entered += 1
            assert leaving[i] == 1                                   # was walking out
            assert np.min(np.linalg.norm(door - pos[i], axis=1)) < 0.3  # ... and at the door
            assert np.min(np.linalg.norm(door - crowd.positions[i], axis=1)) == 0.0  # new one in
        assert (world.distance_to_obstacles(crowd.positions) >= 0.25 - 1e-9).all()
    assert len(crowd) == 12 and entered >= 10 and crowd.next_id == 12 + entered
    near_door = np.linalg.norm(crowd.positions - (5.0, 0.45), axis=1) < 1.0
    assert near_door.mean() < 0.5                                    # they walk in, not queue


def test_same_seed_same_crowd():
    def run():
        crowd = Crowd(make_world(door_room()), 8, np.random.default_rng(11))
        for _ in range(500):
            crowd.step(0.05)
        return crowd

    a, b = run(), run()
    for x, y in zip(a.state, b.state):
        assert np.array_equal(x, y)
