"""Beams through mapped walls (lfcs.localization.through_walls): known answers."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.linemap import LineMap
from lfcs.localization.through_walls import see_through
from lfcs.noise import PAPER_NOISE, point_variance_along
from lfcs.scans.scan import LaserScan
from lfcs.simulation import simple as sm

ROOM = sm.room_map()


def wall_ahead(distance=5.0):
    """One face across the x axis at ``x = distance``, free side towards the origin."""
    return LineMap.from_faces([[distance, -10.0]], [[distance, 10.0]], [[-1.0, 0.0]])


def one_beam(r):
    return LaserScan(np.array([r]), 0.0, math.radians(1.0))


def test_a_beam_ending_beyond_3_sigma_behind_the_wall_sees_through_it():
    sigma = math.sqrt(point_variance_along(5.0, 1.0, PAPER_NOISE))
    for k, through in ((2.9, False), (3.1, True), (-2.0, False), (-40.0, False)):
        st_ = see_through(wall_ahead(5.0), one_beam(5.0 + k * sigma), (0.0, 0.0, 0.0))
        assert st_.fraction == (1.0 if through else 0.0), k
        assert st_.crossing == (0.0 if k < 0 else 1.0)      # short of the wall: not reached
    # the pose covariance widens the test: 0.1 m of x std takes a 0.2 m overshoot
    st_ = see_through(wall_ahead(5.0), one_beam(5.2), (0.0, 0.0, 0.0), np.diag([0.01, 0, 0]))
    assert st_.fraction == 0.0


def test_a_face_seen_from_behind_is_crossed_as_well():
    back = LineMap.from_faces([[5.0, 10.0]], [[5.0, -10.0]], [[1.0, 0.0]])
    assert see_through(back, one_beam(6.0), (0.0, 0.0, 0.0)).fraction == 1.0
    assert see_through(back, one_beam(4.0), (0.0, 0.0, 0.0)).fraction == 0.0


def test_beams_that_cross_no_face_say_nothing_and_transparent_faces_are_not_walls():
    away = see_through(wall_ahead(5.0), one_beam(20.0), (0.0, 0.0, math.pi))
    assert away.crossing == 0.0 and away.fraction == 0.0
    glass = wall_ahead(5.0)
    glass = LineMap.from_faces(glass.start, glass.end, glass.normal, transparent=[True])
    assert see_through(glass, one_beam(8.0), (0.0, 0.0, 0.0)).crossing == 0.0
    empty = LaserScan(np.full(5, np.inf), 0.0, 0.1)
    assert see_through(ROOM, empty, (3.0, 3.0, 0.0)).fraction == 0.0


def test_room_scan_at_its_pose_sees_no_wall_through_a_kidnapped_pose_does():
    rng = np.random.default_rng(4)
    pose = np.array([3.0, 3.0, 0.3])
    scan = sm.raycast(ROOM, pose, rng=rng)
    assert see_through(ROOM, scan, pose).fraction == 0.0
    assert see_through(ROOM, scan, pose + (1.0, 0.5, 0.0)).fraction > 0.2


@settings(max_examples=40, deadline=None)
@given(st.floats(0.5, 6.5), st.floats(0.5, 4.5), st.floats(-math.pi, math.pi))
def test_no_beam_of_a_noiseless_scan_sees_through_the_map_it_was_cast_in(x, y, th):
    pose = np.array([x, y, th])
    scan = sm.raycast(ROOM, pose, noise=None)
    assert see_through(ROOM, scan, pose).fraction == pytest.approx(0.0)


def test_no_return_readings_beyond_max_range_are_no_evidence():
    # a SICK reports no return as 81.9 m: through the wall, but beyond max_range
    assert see_through(wall_ahead(5.0), one_beam(81.9), (0.0, 0.0, 0.0)).fraction == 1.0
    assert see_through(wall_ahead(5.0), one_beam(81.9), (0.0, 0.0, 0.0),
                       max_range=40.0).fraction == 0.0
    assert see_through(wall_ahead(5.0), one_beam(30.0), (0.0, 0.0, 0.0),
                       max_range=40.0).fraction == 1.0


def _fan(ranges, spread=math.radians(20)):
    n = len(ranges)
    return LaserScan(np.asarray(ranges, float), -spread / 2, spread / (n - 1))


def test_beams_through_one_door_sized_face_only_are_a_door_open_now():
    # a 1 m door leaf mapped closed 3 m ahead, beams 2 m beyond it through the doorway
    door = LineMap.from_faces([[3.0, -0.5]], [[3.0, 0.5]], [[-1.0, 0.0]])
    scan = _fan(np.full(9, 5.0), spread=math.radians(15))
    assert see_through(door, scan, (0.0, 0.0, 0.0)).fraction == 1.0
    assert see_through(door, scan, (0.0, 0.0, 0.0), opening=1.2).fraction == 0.0
    # a longer face seen through is a contradiction whatever its neighbours
    wall = LineMap.from_faces([[3.0, -0.8]], [[3.0, 0.8]], [[-1.0, 0.0]])
    assert see_through(wall, scan, (0.0, 0.0, 0.0), opening=1.2).fraction == 1.0
    # so are two door-sized faces seen through at once: a door does not explain both
    two = LineMap.from_faces([[3.0, -0.5], [3.0, 0.0]], [[3.0, 0.0], [3.0, 0.5]],
                             [[-1.0, 0.0], [-1.0, 0.0]])
    assert see_through(two, scan, (0.0, 0.0, 0.0), opening=1.2).fraction == 1.0
