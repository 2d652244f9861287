"""Known answers of lfcs.localization.scan_step (the pose measured against a key scan)."""

import math

import numpy as np
from hypothesis import given, settings, strategies as st

from lfcs.features import ObservedLines
from lfcs.localization.scan_step import KeyScan, absolute_pose, key_lines_map, predict_relative
from lfcs.localization.se2 import compose, compose_jacobians

poses = st.tuples(st.floats(-50, 50), st.floats(-50, 50), st.floats(-3.1, 3.1))
steps = st.tuples(st.floats(-0.5, 0.5), st.floats(-0.2, 0.2), st.floats(-0.3, 0.3))


def _lines(rho, alpha, start, end):
    k = len(rho)
    return ObservedLines(np.array(rho, float), np.array(alpha, float),
                         np.tile(np.diag([1e-4, 1e-5]), (k, 1, 1)), np.full(k, 20),
                         np.array(start, float), np.array(end, float))


WALLS = _lines([2.0, 1.0], [0.0, math.pi / 2], [(2, -1), (-1, 1)], [(2, 1), (1, 1)])


def test_key_lines_without_offset_are_the_scans_own():
    # a wall 2 m ahead (x = 2) and one 1 m to the left (y = 1), sensor frame
    m = key_lines_map(WALLS)
    np.testing.assert_allclose(m.rho, [2.0, 1.0])
    np.testing.assert_allclose(m.alpha, [0.0, math.pi / 2])
    np.testing.assert_allclose(m.normal, [(-1, 0), (0, -1)], atol=1e-12)   # towards the sensor
    np.testing.assert_allclose(m.covariance, WALLS.covariance)


def test_key_lines_carried_through_the_sensor_offset():
    # the laser 0.5 m ahead of the robot: the wall 2 m ahead of it is 2.5 m ahead of the robot
    m = key_lines_map(WALLS, (0.5, 0.0, 0.0))
    np.testing.assert_allclose(m.rho, [2.5, 1.0])
    np.testing.assert_allclose(m.start, [(2.5, -1), (-0.5, 1)])
    # rho_r = rho_s + 0.5 cos(alpha): the wall to the left gains the lever arm's variance
    lever = -0.5 * math.sin(math.pi / 2)
    assert m.covariance[1, 0, 0] == np.float64(1e-4 + lever ** 2 * 1e-5)
    assert m.covariance[1, 0, 1] == np.float64(lever * 1e-5)


@settings(max_examples=50, deadline=None)
@given(poses, steps)
def test_compose_jacobians_match_finite_differences(a, b):
    a, b = np.array(a), np.array(b)
    J_a, J_b = compose_jacobians(a, b)
    for J, x, which in ((J_a, a, 0), (J_b, b, 1)):
        for i in range(3):
            h = np.zeros(3)
            h[i] = 1e-6
            plus = compose(a + h, b) if which == 0 else compose(a, b + h)
            minus = compose(a - h, b) if which == 0 else compose(a, b - h)
            d = plus - minus
            d[2] = math.remainder(d[2], 2 * math.pi)
            np.testing.assert_allclose(d / 2e-6, J[:, i], atol=1e-5)


def test_one_step_from_the_key_is_the_odometry_prediction():
    # from the key itself (rel = 0, no uncertainty) one step gives the step and its noise,
    # rotated into the map: F P F^T + Q, the nominal prediction
    key = KeyScan(np.array([1.0, 2.0, math.pi / 2]), np.diag([0.1, 0.2, 0.03]), WALLS,
                  np.zeros(3), np.zeros((3, 3)))
    Q = np.diag([0.04, 0.01, 0.002])                  # robot frame: along, across, heading
    rel, rel_cov = predict_relative(key.rel, key.rel_cov, np.array([0.5, 0.0, 0.1]), Q)
    np.testing.assert_allclose(rel, [0.5, 0.0, 0.1])
    np.testing.assert_allclose(rel_cov, Q)
    pose, P = absolute_pose(key, rel, rel_cov)
    np.testing.assert_allclose(pose, [1.0, 2.5, math.pi / 2 + 0.1], atol=1e-12)
    F = np.array([[1, 0, -0.5], [0, 1, 0], [0, 0, 1]])          # the lever of the heading
    R = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])             # robot x is map y
    np.testing.assert_allclose(P, F @ key.P @ F.T + R @ Q @ R.T, atol=1e-12)


def test_a_measured_relative_pose_leaves_the_key_uncertainty_once():
    key = KeyScan(np.zeros(3), np.diag([0.01, 0.01, 0.001]), WALLS, np.zeros(3),
                  np.zeros((3, 3)))
    # ten steps of 0.5 m straight on: the relative pose is 5 m ahead, its lateral and heading
    # uncertainty measured down to almost nothing by the key scan's walls
    pose, P = absolute_pose(key, np.array([5.0, 0.0, 0.0]), np.diag([0.25, 1e-6, 1e-8]))
    np.testing.assert_allclose(pose, [5.0, 0.0, 0.0])
    # the key's heading error moves the robot sideways by 5 m x the heading's std
    assert P[1, 1] == np.float64(0.01 + 25 * 0.001 + 1e-6)
    assert P[0, 0] == np.float64(0.01 + 0.25)
