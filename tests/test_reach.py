"""How far odometry can have carried a lost track, and the lead a jump beyond it needs."""

import math
from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.localization.alternatives import Alternatives
from lfcs.localization.recovery.reach import OdometricReach
from lfcs.localization.recovery.recover import Recovery, RecoveryParams
from lfcs.localization.scan_step import KeyScan
from lfcs.simulation import simple as sm

ROOM = sm.room_map()


def test_no_anchor_reaches_everywhere():
    reach = OdometricReach()
    assert reach.radius == math.inf
    assert reach.within([[1e6, -1e6], [0.0, 0.0]]).tolist() == [True, True]


def test_reach_is_twice_the_path_plus_three_std_of_the_anchor():
    reach = OdometricReach(factor=2.0, sigmas=3.0)
    reach.anchor([1.0, 2.0, 0.3], np.diag([0.04, 0.01, 0.001]), odom=[5.0, 5.0, 0.0])
    assert reach.radius == 3.0 * 0.2                        # major axis std 0.2 m
    for odom in ([8.0, 9.0, 0.0], [5.0, 5.0, 3.0], [5.0, 5.0, 0.0]):   # 5 m, back 5 m, turn
        reach.drive(odom)
    assert reach.travel == 10.0                             # whatever the sign of the steps
    assert math.isclose(reach.radius, 20.6)
    assert reach.within([[1.0, 22.5], [1.0, 22.7], [-19.5, 2.0]]).tolist() == [True, False, True]
    reach.anchor([0.0, 0.0, 0.0], np.zeros((3, 3)), odom=None)    # tracked again: reset
    reach.drive(None)
    reach.drive([1.0, 0.0, 0.0])                            # the first pose only starts the sum
    assert reach.travel == 0.0 and reach.radius == 0.0


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=2, max_size=20))
def test_path_length_does_not_depend_on_the_direction_it_is_driven(points):
    ahead, back = OdometricReach(), OdometricReach()
    for reach, seq in ((ahead, points), (back, points[::-1])):
        reach.anchor([0.0, 0.0, 0.0], np.zeros((3, 3)), odom=None)
        for x, y in seq:
            reach.drive([x, y, 0.0])
    assert math.isclose(ahead.travel, back.travel, rel_tol=1e-9, abs_tol=1e-9)


def _deciding(rec, hyps, means):
    """A global search of a track lost after tracking, its scans contradicting it, with
    hypotheses pinned in every direction and these mean scores."""
    rec._reset("global")
    rec.hyps, rec.seen = np.array(hyps, float), 5
    rec.total = 5.0 * np.array(means, float)
    rec.constraint = np.repeat(10.0 * np.eye(2)[None], len(hyps), 0)
    rec.filter_total, rec.filter_through = 0.0, 5.0
    return rec._decide(np.array([3.0, 3.0, 0.0]), np.diag([1.0, 1.0, 0.1]))


def test_a_look_alike_beyond_the_odometrys_reach_needs_the_track_margin():
    rec = Recovery(RecoveryParams(), ROOM)                  # margin 0.05, track_margin 0.2
    rec.tracked(np.array([3.0, 3.0, 0.0]), np.diag([0.01, 0.01, 0.001]), (0.0, 0.0, 0.0))
    rec.reach.drive((0.0, 0.0, 0.0))
    rec.reach.drive((2.0, 0.0, 0.0))                        # lost, then 2 m driven: 4.3 m reach
    far, near = [33.0, 3.0, 0.0], [5.0, 3.0, 0.0]
    out = _deciding(rec, [far, near], [0.75, 0.70])         # 30 m away, a 0.05 lead: refused
    assert out[2] and "relocalized" not in [k for k, _ in rec.events]
    out = _deciding(rec, [far, near], [0.95, 0.70])         # a 0.25 lead: a kidnap, taken
    assert not out[2] and out[0][0] == 33.0
    rec.trust_filter = True
    rec.tracked(np.array([3.0, 3.0, 0.0]), np.diag([0.01, 0.01, 0.001]), (2.0, 0.0, 0.0))
    rec.reach.drive((4.0, 0.0, 0.0))
    out = _deciding(rec, [near, far], [0.75, 0.70])         # 2 m away after 2 m: 0.05 will do
    assert not out[2] and out[0][0] == 5.0


def test_without_a_tracked_pose_the_usual_margin_applies():
    rec = Recovery(RecoveryParams(), ROOM)
    rec.start_global()                                      # lfcs run --global: no anchor
    out = _deciding(rec, [[33.0, 3.0, 0.0], [5.0, 3.0, 0.0]], [0.75, 0.70])
    assert not out[2] and out[0][0] == 33.0


def _key():
    return KeyScan(np.zeros(3), np.eye(3), None, np.zeros(3), np.zeros((3, 3)))


def test_a_key_scan_is_carried_over_one_scan_that_does_not_pair_not_two():
    run = SimpleNamespace(_measured=None)
    nominal, key = SimpleNamespace(n_used=0), _key()
    rel, rel_cov = np.array([0.1, 0.0, 0.01]), np.eye(3) * 1e-3
    assert Alternatives._missed(run, nominal, key, rel, rel_cov) is nominal
    assert key.missed and run._measured[0] is rel           # carried: the next scan tries it
    run._measured = None
    Alternatives._missed(run, nominal, key, rel, rel_cov)   # a second miss in a row
    assert run._measured is None                            # this scan becomes the next key


def test_a_scan_the_map_corrected_is_not_measured_against_the_key():
    run, key = SimpleNamespace(_measured=None), _key()
    Alternatives._missed(run, SimpleNamespace(n_used=2), key, np.zeros(3), np.eye(3))
    assert run._measured is None and not key.missed
