"""Beams seen through the map (lfcs.localization.recovery.consistency): known answers on one
wall, the back of a wall, the pose covariance; exact scans in a room see through nothing."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.linemap import LineMap
from lfcs.localization.recovery.consistency import first_crossings, see_through
from lfcs.scans.scan import LaserScan
from lfcs.simulation import simple as sm

#: one wall along x = 5 from y = -5 to 5, its free side x < 5 (normal -x)
WALL = LineMap.from_faces([(5.0, -5.0)], [(5.0, 5.0)], [(-1.0, 0.0)],
                          covariance=np.array([[[1e-6, 0.0], [0.0, 1e-8]]]))


def fan(ranges_of, n=31, half=math.radians(30)):
    """A scan of ``n`` beams over ``[-half, half]``, ranges ``ranges_of(bearing)``."""
    b = np.linspace(-half, half, n)
    return LaserScan(ranges_of(b), float(b[0]), float(b[1] - b[0]), 0.0, 80.0)


def to_wall(x0):
    """Ranges from ``(x0, 0)`` facing +x to the wall x = 5."""
    return lambda b: (5.0 - x0) / np.cos(b)


def test_first_crossings_picks_the_nearest_segment_within_range():
    start = np.array([[2.0, -1.0], [1.0, -1.0], [3.0, 5.0]])
    end = np.array([[2.0, 1.0], [1.0, 1.0], [3.0, 6.0]])
    k = first_crossings((0.0, 0.0), np.array([0.0, 0.0, math.pi]), np.array([5.0, 0.5, 5.0]),
                        start, end)
    assert k.tolist() == [1, -1, -1]     # the x = 1 segment; too short a range; behind


def test_the_right_pose_sees_through_nothing_one_closer_to_the_wall_everything():
    scan = fan(to_wall(0.0))
    assert see_through(WALL, scan, (0.0, 0.0, 0.0)).fraction == 0.0
    c = see_through(WALL, scan, (0.5, 0.0, 0.0))          # 0.5 m nearer: every end behind it
    assert c.fraction == 1.0 and (c.face == 0).all()
    assert see_through(WALL, scan, (-0.5, 0.0, 0.0)).fraction == 0.0   # short: not through


def test_the_pose_covariance_and_the_beam_noise_set_the_margin():
    scan = fan(to_wall(0.0))
    assert see_through(WALL, scan, (0.06, 0.0, 0.0)).fraction == 0.0    # < 3 x 2.6 cm
    assert see_through(WALL, scan, (0.1, 0.0, 0.0)).fraction == 1.0
    P = np.diag([0.1 ** 2, 1e-6, 1e-8])                                  # x known to 10 cm
    assert see_through(WALL, scan, (0.1, 0.0, 0.0), P).fraction == 0.0
    assert see_through(WALL, scan, (0.5, 0.0, 0.0), P).fraction == 1.0


def test_a_wall_seen_from_behind_is_crossed_only_a_wall_thickness_beyond():
    # the sensor at x = 6 looks back (-x) at the unmapped back of the wall
    back = fan(lambda b: 0.3 / np.cos(b) + 1.0 / np.cos(b))             # ends at x = 4.7
    assert see_through(WALL, back, (6.0, 0.0, math.pi)).fraction == 0.0
    through = fan(lambda b: 2.0 / np.cos(b))                              # ends at x = 4.0
    assert see_through(WALL, through, (6.0, 0.0, math.pi)).fraction == 1.0
    assert see_through(WALL, through, (6.0, 0.0, math.pi), wall_thickness=1.5).fraction == 0.0


def test_a_sensor_on_the_faces_line_does_not_say_its_side():
    scan = fan(lambda b: np.full(b.shape, 3.0), half=math.radians(80))
    assert see_through(WALL, scan, (5.0, -1.0, math.pi / 2)).fraction == 0.0


def test_invalid_beams_are_not_counted_and_an_empty_scan_contradicts_nothing():
    r = to_wall(0.0)(np.linspace(-math.radians(30), math.radians(30), 31))
    r[:10] = np.nan
    scan = LaserScan(r, -math.radians(30), math.radians(2), 0.0, 80.0)
    c = see_through(WALL, scan, (0.5, 0.0, 0.0))
    assert c.fraction == 1.0 and len(c.through) == 21
    empty = LaserScan(np.full(5, np.nan), 0.0, 0.1)
    assert see_through(WALL, empty, (0.5, 0.0, 0.0)).fraction == 0.0
    assert see_through(LineMap.empty(), scan, (0.5, 0.0, 0.0)).fraction == 0.0


ROOM = sm.room_map()


@settings(max_examples=40, deadline=None)
@given(st.floats(1.0, 9.0), st.floats(1.0, 7.0), st.floats(-math.pi, math.pi))
def test_an_exact_scan_in_the_room_sees_through_nothing_at_its_own_pose(x, y, th):
    if abs(x - 6.5) < 0.6 and abs(y - 5.0) < 0.6:        # inside the pillar
        return
    scan = sm.raycast(ROOM, (x, y, th), noise=None)               # exact ranges
    assert see_through(ROOM, scan, (x, y, th)).fraction == 0.0
    moved = see_through(ROOM, scan, (x, y, th + math.radians(25))).fraction
    assert 0.0 <= moved <= 1.0
