"""The linear odometry motion model: known answers and scan-rate independence."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.localization.motion.odometry import OdometryModel, OdometryParams, increment
from lfcs.localization.se2 import between, compose, invert
from lfcs.testing import check_motion_model


def test_conforms_to_the_motion_model_protocol():
    check_motion_model(OdometryModel())


def test_straight_metre_known_variance():
    p = OdometryParams(trans_per_m=0.01, trans_per_rad=0, trans_per_s=0, rot_per_rad=0,
                       rot_per_m=0.0004, rot_per_s=0)
    pose, P = OdometryModel(p).predict((0, 0, 0), np.zeros((3, 3)), (0, 0, 0), (1, 0, 0))
    np.testing.assert_allclose(pose, (1, 0, 0))
    np.testing.assert_allclose(np.diag(P), (0.01, 0.01, 0.0004))


def test_scale_and_drift_correct_the_increment():
    u = increment((0, 0, 0), (2, 0, 0), scale=1.05, drift=-0.07)
    np.testing.assert_allclose(u, (2.1, 0.0, -0.14))


def test_noise_floor_grows_with_time_when_standing_still():
    p = OdometryParams(trans_per_s=1e-4, rot_per_s=1e-5)
    _, P = OdometryModel(p).predict((0, 0, 0), np.zeros((3, 3)), (0, 0, 0), (0, 0, 0), dt=2.0)
    np.testing.assert_allclose(np.diag(P), (2e-4, 2e-4, 2e-5))


@settings(max_examples=30, deadline=None)
@given(n=st.integers(2, 40), length=st.floats(0.1, 5.0), turn=st.floats(-2.0, 2.0))
def test_variance_does_not_depend_on_how_many_steps(n, length, turn):
    """An arc driven in 1 step or in n steps: (almost) the same heading variance and the
    same position variance to first order -- the quadratic model gives 1/n of it."""
    model = OdometryModel()
    arc = [(length * k / n * math.cos(turn * k / n / 2), length * k / n *
            math.sin(turn * k / n / 2), turn * k / n) for k in range(n + 1)]
    x, P = np.zeros(3), np.zeros((3, 3))
    for a, b in zip(arc[:-1], arc[1:]):
        x, P = model.predict(x, P, a, b, dt=0.1)
    # heading variance is exactly additive
    one = model.predict(np.zeros(3), np.zeros((3, 3)), arc[0], arc[-1], dt=0.1 * n)[1]
    seg = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(arc[:-1], arc[1:]))
    p = model.params
    expected = p.rot_per_rad * abs(turn) + p.rot_per_m * seg + p.rot_per_s * 0.1 * n
    assert P[2, 2] == pytest.approx(expected, rel=1e-9)
    assert one[2, 2] == pytest.approx(p.rot_per_rad * abs(turn) + p.rot_per_m *
                                      math.hypot(*arc[-1][:2]) + p.rot_per_s * 0.1 * n,
                                      rel=1e-9)
    np.testing.assert_allclose(x, arc[-1], atol=1e-9)


def test_se2_between_inverts_compose():
    a, b = np.array([1.0, -2.0, 0.7]), np.array([0.3, 0.4, -2.5])
    np.testing.assert_allclose(between(a, compose(a, b)), b, atol=1e-12)
    np.testing.assert_allclose(compose(a, invert(a)), 0.0, atol=1e-12)
