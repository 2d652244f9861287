"""The lying-odometry suite: each fault's known answer on a hand-made log, seeds, streams."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.localization.motion.faults import (
    LYING_SUITE,
    drop_odometry,
    heading_drift,
    jumps,
    lying_variant,
    reversals_forward,
    rewrite_odometry,
    scale_error,
)
from lfcs.localization.se2 import between
from lfcs.scans.scan import LaserScan, OdometryEvent, ScanEvent

SCAN = LaserScan(np.ones(5), -0.5, 0.25)


def straight_log(steps, forward=True):
    """Odometry driving along x, 0.1 m per step (backwards when not ``forward``): a message
    and a scan with its attached pose per step."""
    sign = 1.0 if forward else -1.0
    events = []
    for k in range(steps):
        pose = (sign * 0.1 * k, 0.0, 0.0)
        events.append(OdometryEvent(0.1 * k, pose))
        events.append(ScanEvent(0.1 * k + 0.01, SCAN, pose))
    return events


def poses(events, kind):
    return np.array([e.pose if kind is OdometryEvent else e.odom_pose
                     for e in events if isinstance(e, kind)])


def test_unchanged_increments_give_the_same_poses_and_events():
    rng = np.random.default_rng(3)
    events = [ScanEvent(0.05 * k, SCAN, tuple(rng.normal(size=3))) for k in range(20)]
    out = rewrite_odometry(events, lambda t, u, s: u)
    assert np.allclose(poses(out, ScanEvent), poses(events, ScanEvent))
    assert [e.t for e in out] == [e.t for e in events]
    assert all(o.scan is e.scan for o, e in zip(out, events))


def test_reversals_read_as_forward():
    back = straight_log(11, forward=False)
    out = reversals_forward(back)
    assert np.allclose(poses(out, ScanEvent)[-1], (1.0, 0.0, 0.0))      # 1 m back -> forward
    assert np.allclose(poses(out, OdometryEvent)[-1], (1.0, 0.0, 0.0))
    fwd = straight_log(11)
    assert np.allclose(poses(reversals_forward(fwd), ScanEvent), poses(fwd, ScanEvent))


def test_scale_error_and_heading_drift():
    events = straight_log(11)
    assert np.allclose(poses(scale_error(events, 1.05), ScanEvent)[-1], (1.05, 0.0, 0.0))
    drifted = poses(heading_drift(events, math.radians(2.0)), ScanEvent)
    assert drifted[-1, 2] == pytest.approx(math.radians(2.0))          # 1 m driven: 2 deg
    assert np.hypot(*drifted[-1, :2]) < 1.0 and drifted[-1, 1] > 0     # curving left


def test_jumps_every_n_scans_in_both_streams_seeded():
    events = straight_log(450)
    out = jumps(events, every=200, distance=0.5, seed=7)
    # at scans 200 and 400; a message 10 ms before a scan jumps with the next one
    for kind, at in ((ScanEvent, [199, 399]), (OdometryEvent, [200, 400])):
        diff = poses(out, kind) - poses(events, kind)
        step = np.hypot(*np.diff(diff[:, :2], axis=0).T)
        assert np.flatnonzero(step > 1e-9).tolist() == at
        assert np.allclose(step[at], 0.5)
    again = jumps(events, every=200, distance=0.5, seed=7)
    assert np.array_equal(poses(again, ScanEvent), poses(out, ScanEvent))
    other = jumps(events, every=200, distance=0.5, seed=8)
    assert not np.allclose(poses(other, ScanEvent), poses(out, ScanEvent))


def test_drop_removes_messages_and_attached_poses_seeded():
    events = straight_log(1000)
    out = drop_odometry(events, 0.1, seed=1)
    n_msg = sum(isinstance(e, OdometryEvent) for e in out)
    no_pose = sum(isinstance(e, ScanEvent) and e.odom_pose is None for e in out)
    assert sum(isinstance(e, ScanEvent) for e in out) == 1000          # every scan kept
    assert 0.07 < (1000 - n_msg) / 1000 < 0.13 and 0.07 < no_pose / 1000 < 0.13
    assert [type(e) for e in drop_odometry(events, 0.1, seed=1)] == [type(e) for e in out]


def test_suite_names_and_unknown_variant():
    assert set(LYING_SUITE) == {"reversals", "scale", "drift", "jumps", "drop"}
    events = straight_log(5)
    assert lying_variant(events, "clean") == events
    with pytest.raises(ValueError, match="unknown lying-odometry variant"):
        lying_variant(events, "sideways")


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-0.3, 0.3), st.floats(-0.1, 0.1), st.floats(-0.5, 0.5)),
                min_size=2, max_size=30))
def test_reversals_never_report_a_backward_step(incs):
    pose, events = (0.0, 0.0, 0.0), []
    for k, u in enumerate(incs):
        c, s = math.cos(pose[2]), math.sin(pose[2])
        pose = (pose[0] + c * u[0] - s * u[1], pose[1] + s * u[0] + c * u[1], pose[2] + u[2])
        events.append(ScanEvent(float(k), SCAN, pose))
    out = poses(reversals_forward(events), ScanEvent)
    steps = np.array([between(a, b) for a, b in zip(out[:-1], out[1:])])
    orig = np.array([between(a, b) for a, b in zip(poses(events, ScanEvent)[:-1],
                                                     poses(events, ScanEvent)[1:])])
    assert np.all(steps[:, 0] >= -1e-9)
    assert np.allclose(np.hypot(steps[:, 0], steps[:, 1]), np.hypot(orig[:, 0], orig[:, 1]))
    assert np.allclose(steps[:, 2], orig[:, 2])
