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


def test_gross_alternatives_widen_the_nominal_step_and_reverse_its_translation():
    model = OdometryModel(OdometryParams(gross_sigma_xy=0.5, gross_sigma_theta_deg=10.0))
    pose, P0 = np.array([1.0, 2.0, 0.5]), np.diag([1e-4, 1e-4, 1e-5])
    o0, o1 = (0.0, 0.0, 0.0), (0.2, 0.0, 0.1)                  # 0.2 m forward, turning
    nominal, Pn = model.predict(pose, P0, o0, o1, dt=0.1)
    alts = dict((name, (x, P)) for name, x, P in model.alternatives(pose, P0, o0, o1, dt=0.1))
    assert set(alts) == {"gross", "reversed"}
    np.testing.assert_allclose(alts["gross"][0], nominal)
    np.testing.assert_allclose(alts["gross"][1] - Pn, np.diag([0.25, 0.25,
                                                               math.radians(10) ** 2]))
    back = compose(pose, (-0.2, 0.0, 0.1))                      # the same step, reversing
    np.testing.assert_allclose(alts["reversed"][0], back, atol=1e-12)
    still = model.alternatives(pose, P0, o0, (0.0, 0.0, 0.3))  # a turn on the spot
    assert [name for name, _, _ in still] == ["gross"]
    none = OdometryModel(OdometryParams(gross_sigma_xy=0, gross_sigma_theta_deg=0,
                                        reversal=False))
    assert none.alternatives(pose, P0, o0, o1) == []


def test_the_heading_gross_step_widens_the_heading_only_and_drives_nothing():
    model = OdometryModel(OdometryParams(gross_sigma_xy=0.5, gross_sigma_theta_deg=10.0,
                                         gross_inflation=10.0, gross_memory_m=0.5))
    pose, P0 = np.array([1.0, 2.0, 0.5]), np.diag([1e-4, 1e-4, 1e-5])
    o0, o1 = (0.0, 0.0, 0.0), (0.0, 0.0, 0.3)                   # a turn on the spot
    x, P = model.heading_gross(pose, P0, o0, o1, dt=0.1)
    nominal, Pn = model.predict(pose, P0, o0, o1, dt=0.1)
    np.testing.assert_allclose(x, nominal)
    np.testing.assert_allclose(P - Pn, np.diag([0.0, 0.0, math.radians(10) ** 2]))
    model.gross_error("gross")                                  # 0.5 m of distrust left
    for _ in range(3):
        model.heading_gross(pose, P0, o0, (0.2, 0.0, 0.0))      # trying is not driving
    assert model._distrust_m == 0.5
    still = OdometryModel(OdometryParams(gross_sigma_theta_deg=0.0))
    assert still.heading_gross(pose, P0, o0, o1) is None


def test_noise_inflated_after_a_gross_error_for_the_metres_configured():
    model = OdometryModel(OdometryParams(gross_inflation=10.0, gross_memory_m=0.5))
    step = ((0.0, 0.0, 0.0), (0.2, 0.0, 0.0))
    base = model.predict(np.zeros(3), np.zeros((3, 3)), *step, dt=0.1)[1]
    model.alternatives(np.zeros(3), np.zeros((3, 3)), *step)   # trying is not driving
    model.gross_error("gross")
    inflated = [model.predict(np.zeros(3), np.zeros((3, 3)), *step, dt=0.1)[1]
                for _ in range(4)]
    for P in inflated[:3]:                                      # 0.6 m: three steps
        np.testing.assert_allclose(P, 10 * base)
    np.testing.assert_allclose(inflated[3], base)


def test_the_sign_flip_hypothesis_is_the_reversed_step_with_the_nominal_noise():
    model = OdometryModel()
    pose, P0 = np.array([1.0, 2.0, 0.5]), np.diag([1e-4, 1e-4, 1e-5])
    o0, o1 = (0.0, 0.0, 0.0), (0.2, 0.05, 0.1)
    x, P = model.flipped(pose, P0, o0, o1, dt=0.1)
    np.testing.assert_allclose(x, compose(pose, (-0.2, -0.05, 0.1)), atol=1e-12)
    # the nominal step's noise (same distance and turn); only the lever arms change sign
    Pn = model.predict(pose, P0, o0, o1, dt=0.1)[1]
    np.testing.assert_allclose(np.diag(P), np.diag(Pn), rtol=1e-9)
    assert np.sign(P[0, 2]) == -np.sign(Pn[0, 2])
    assert model.flipped(pose, P0, o0, (0.0, 0.0, 0.3)) is None       # a turn on the spot
    assert OdometryModel(OdometryParams(reversal=False)).flipped(pose, P0, o0, o1) is None


def test_the_sign_stays_suspect_for_the_metres_configured_after_a_reversal():
    model = OdometryModel(OdometryParams(reversal_memory_m=0.5))
    step = ((0.0, 0.0, 0.0), (0.2, 0.0, 0.0))
    assert not model.sign_suspect
    model.gross_error("gross")                     # a jump says nothing of the sign
    assert not model.sign_suspect
    model.gross_error("flipped")
    suspect = []
    for _ in range(4):
        model.predict(np.zeros(3), np.zeros((3, 3)), *step)
        suspect.append(model.sign_suspect)
    assert suspect == [True, True, False, False]   # 0.5 m: within the first 0.4, not after 0.6
