import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.localization.motion.diffdrive import (DiffDriveModel, DiffDriveParams, apply_motion,
                                      motion_jacobians, relative_motion)

poses = st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(-3.1, 3.1))


@settings(max_examples=80, deadline=None)
@given(poses, poses)
def test_relative_motion_reproduces_the_odometry(a, b):
    # min_translation=0: below the default 0.1 mm a motion is taken as a pure rotation
    motion = relative_motion(a, b, min_translation=0.0)
    out = apply_motion(a, motion)
    np.testing.assert_allclose(out[:2], b[:2], atol=1e-9)
    assert math.remainder(out[2] - b[2], 2 * math.pi) == pytest.approx(0, abs=1e-9)


def test_known_motion_and_reversing():
    assert relative_motion((0, 0, 0), (1, 1, math.pi / 2)) == pytest.approx(
        (math.pi / 4, math.sqrt(2), math.pi / 4))
    rot1, trans, rot2 = relative_motion((0, 0, 0), (-1, 0, 0))
    assert (rot1, trans, rot2) == pytest.approx((0.0, -1.0, 0.0))
    assert relative_motion((0, 0, 0), (0, 0, 0.3)) == pytest.approx((0, 0, 0.3))


def test_prediction_moves_the_estimate_in_the_map_frame():
    model = DiffDriveModel()
    # odometry says 1 m forward; the estimate is rotated 90 deg w.r.t. odom: it moves along +y
    pose, cov = model.predict([2.0, 3.0, math.pi / 2], np.zeros((3, 3)), [0, 0, 0], [1, 0, 0])
    np.testing.assert_allclose(pose, [2.0, 4.0, math.pi / 2], atol=1e-12)
    p = DiffDriveParams()
    # straight 1 m: var(trans) = a3, var(rot1)=var(rot2)=a2 -> heading var 2 a2
    assert cov[2, 2] == pytest.approx(2 * p.alpha2)
    assert cov[1, 1] == pytest.approx(p.alpha3)
    assert cov[0, 0] == pytest.approx(p.alpha2)      # lateral: rot1 noise times 1 m


def test_noise_grows_with_translation_and_rotation():
    model = DiffDriveModel(DiffDriveParams(alpha1=0.1, alpha2=0.01, alpha3=0.02, alpha4=0.001))
    covs = [model.predict([0, 0, 0], np.zeros((3, 3)), [0, 0, 0], m)[1]
            for m in ([0.5, 0, 0], [1.0, 0, 0], [1.0, 0, 1.0])]
    traces = [np.trace(c) for c in covs]
    assert traces[0] < traces[1] < traces[2]
    zero = model.predict([0, 0, 0], np.eye(3) * 0.01, [1, 1, 1], [1, 1, 1])[1]
    np.testing.assert_allclose(zero, np.eye(3) * 0.01)


def test_jacobians_match_finite_differences():
    pose, motion = np.array([1.0, 2.0, 0.4]), (0.3, 1.2, -0.2)
    G, V = motion_jacobians(pose, motion)
    for j in range(3):
        d = np.zeros(3)
        d[j] = 1e-6
        np.testing.assert_allclose(G[:, j], (apply_motion(pose + d, motion)
                                             - apply_motion(pose - d, motion)) / 2e-6, atol=1e-6)
        m1, m2 = np.add(motion, d), np.subtract(motion, d)
        np.testing.assert_allclose(V[:, j], (apply_motion(pose, m1) - apply_motion(pose, m2)) / 2e-6,
                                   atol=1e-6)


def test_params_forbid_unknown_keys():
    with pytest.raises(Exception):
        DiffDriveParams(alpha5=1)


@settings(max_examples=60, deadline=None)
@given(poses, poses, poses, st.booleans())
def test_compiled_prediction_equals_the_reference_functions(est, a, b, still):
    from lfcs.localization.motion.diffdrive import motion_noise

    b = a if still else b
    params = DiffDriveParams(alpha1=0.1, alpha2=0.01, alpha3=0.02, alpha4=0.003)
    P = np.diag([0.1, 0.2, 0.05]) + 0.01
    pose, cov = DiffDriveModel(params).predict(est, P, a, b)
    motion = relative_motion(a, b, params.min_translation)
    G, V = motion_jacobians(est, motion)
    np.testing.assert_allclose(pose[:2], apply_motion(est, motion)[:2], atol=1e-9)
    assert math.remainder(pose[2] - apply_motion(est, motion)[2], 2 * math.pi) == pytest.approx(0, abs=1e-9)
    np.testing.assert_allclose(cov, G @ P @ G.T + V @ motion_noise(motion, params) @ V.T,
                               atol=1e-9)
