"""Maximum-likelihood odometry noise: recovers the noise that generated the data."""

import math

import numpy as np
import pytest

from lfcs.localization.motion.fit import consecutive_nees, fit_odometry, nees_band, pose_pairs
from lfcs.localization.motion.odometry import NOISE_COEFFICIENTS, OdometryModel, OdometryParams
from lfcs.localization.se2 import compose


def test_nees_band_of_a_mean():
    lo, hi = nees_band(100)
    assert lo < 3 < hi
    assert (lo, hi) == pytest.approx((2.54, 3.50), abs=0.02)   # chi2(300) quantiles / 100


def _walk(rng, n=3000, true=OdometryParams(trans_per_m=4e-3, trans_per_rad=0.0,
                                           trans_per_s=0.0, rot_per_rad=1e-2, rot_per_m=2e-3,
                                           rot_per_s=0.0)):
    """Odometry of a random walk and the true poses it comes from (known linear noise)."""
    odom = np.zeros((n, 3))
    truth = np.zeros((n, 3))
    for k in range(1, n):
        u = np.array([rng.uniform(0.0, 0.1), 0.0, rng.normal(0, 0.05)])
        odom[k] = compose(odom[k - 1], u)
        d, r = abs(u[0]), abs(u[2])
        sd_t = math.sqrt(true.trans_per_m * d)
        sd_r = math.sqrt(true.rot_per_rad * r + true.rot_per_m * d)
        noisy = u + rng.normal(0, 1, 3) * [sd_t, sd_t, sd_r]
        truth[k] = compose(truth[k - 1], noisy)
    return np.arange(n) * 0.1, odom, truth, true


def test_fit_recovers_the_generating_noise_and_is_consistent():
    rng = np.random.default_rng(2)
    t, odom, truth, true = _walk(rng)
    known = np.zeros(len(t), bool)
    known[::10] = True                       # a known pose every 10 scans
    pairs = pose_pairs(known)
    fit = fit_odometry(t, odom, truth, pairs, fit_bias=False)
    p = fit.params
    assert p.trans_per_m == pytest.approx(true.trans_per_m, rel=0.25)
    # the heading variance a pair accumulates is what the data pins down, not its split
    # between turning and driving: per pair E sum |dtheta| = 10 * 0.05 sqrt(2/pi) rad and
    # E sum d = 10 * 0.05 m
    turned, driven = 10 * 0.05 * math.sqrt(2 / math.pi), 10 * 0.05
    assert p.rot_per_rad * turned + p.rot_per_m * driven == pytest.approx(
        true.rot_per_rad * turned + true.rot_per_m * driven, rel=0.25)
    nees = consecutive_nees(OdometryModel(p), t, odom, truth, pairs)
    lo, hi = nees_band(len(nees))
    assert lo <= nees.mean() <= hi
    # a model 10x too confident is far outside the band
    small = OdometryParams(**{k: getattr(p, k) / 10 for k in NOISE_COEFFICIENTS})
    assert consecutive_nees(OdometryModel(small), t, odom, truth, pairs).mean() > 5 * hi


def _chained(model, t, odom, start, i, j):
    """The pose and covariance the filter would predict from scan i to j (per step)."""
    x, P = np.asarray(start, float), np.zeros((3, 3))
    for k in range(i, j):
        x, P = model.predict(x, P, odom[k], odom[k + 1], dt=t[k + 1] - t[k])
    return x, P


def test_all_pairs_at_once_equal_the_filter_chained_step_by_step():
    from lfcs.geometry import angle_diff
    from lfcs.localization.motion.fit import _bases

    rng = np.random.default_rng(5)
    t, odom, truth, _ = _walk(rng, n=120)
    t = t + rng.uniform(0, 0.05, len(t)).cumsum()          # uneven intervals
    known = rng.random(len(t)) < 0.2
    known[[0, -1]] = True
    pairs = pose_pairs(known)
    c = rng.uniform(1e-4, 1e-2, 6)
    params = OdometryParams(**dict(zip(("trans_per_m", "trans_per_rad", "trans_per_s",
                                        "rot_per_rad", "rot_per_m", "rot_per_s"), c)),
                            scale=1.04, drift=-0.03)
    E, B = _bases(t, odom, truth, pairs, params.scale, params.drift)
    model = OdometryModel(params)
    for n, (i, j) in enumerate(zip(pairs.i, pairs.j)):
        x, P = _chained(model, t, odom, truth[i], i, j)
        assert E[n, :2] == pytest.approx(truth[j, :2] - x[:2], abs=1e-9)
        assert E[n, 2] == pytest.approx(float(angle_diff(truth[j, 2], x[2])), abs=1e-9)
        assert np.einsum("p,pab->ab", c, B[n]) == pytest.approx(P, abs=1e-12)


def test_likelihood_gradient_and_information_are_the_derivatives():
    from lfcs.localization.motion.fit import _bases, _score_terms

    rng = np.random.default_rng(3)
    t, odom, truth, _ = _walk(rng, n=200)
    pairs = pose_pairs(np.arange(len(t)) % 7 == 0)
    E, B = _bases(t, odom, truth, pairs, 1.0, 0.0)
    c = np.array([3e-3, 1e-3, 1e-4, 1e-2, 1e-3, 1e-4])
    value, grad, fisher = _score_terms(c, E, B)
    h = 1e-9
    numeric = [(_score_terms(c + h * e, E, B)[0] - _score_terms(c - h * e, E, B)[0]) / (2 * h)
               for e in np.eye(6)]
    assert grad == pytest.approx(numeric, rel=1e-4, abs=1.0)
    # the information is the expected second derivative: positive semi-definite, symmetric
    assert fisher == pytest.approx(fisher.T) and np.linalg.eigvalsh(fisher).min() > -1e-6


def test_scoring_reaches_the_one_parameter_optimum_in_closed_form():
    """One coefficient, P = c B: the ML estimate is sum e^T B^-1 e / (3 K)."""
    from lfcs.localization.motion.fit import _fit_noise

    rng = np.random.default_rng(8)
    K = 400
    B = np.zeros((K, 6, 3, 3))
    B[:, 3] = np.eye(3) * rng.uniform(0.5, 2.0, (K, 1, 1))
    E = rng.normal(0, 1, (K, 3)) * np.sqrt(0.02 * B[:, 3, 0, 0])[:, None]
    c, nll, converged = _fit_noise(E, B, np.full(6, 1e-3))
    expected = np.sum(E * E / B[:, 3, 0, 0][:, None]) / (3 * K)
    assert converged and c[3] == pytest.approx(expected, rel=1e-6)
    assert (c[[0, 1, 2, 4, 5]] == 1e-3).all()   # no information on them: left as they were


def test_degenerate_pairings_are_named():
    from lfcs.localization.motion.fit import pairing_problem

    rng = np.random.default_rng(1)
    t, odom, truth, _ = _walk(rng, n=100)
    every = np.ones(len(t), bool)
    assert pairing_problem(t, odom, truth, pose_pairs(every)) is None
    assert "only 5 consecutive" in pairing_problem(t, odom, truth, pose_pairs(every[:6]))
    same = np.tile([1.0, 2.0, 0.5], (len(t), 1))
    assert "all 100 known poses are the same pose" in pairing_problem(t, odom, same,
                                                                     pose_pairs(every))
    still = np.zeros_like(odom)
    assert "neither moves nor advances" in pairing_problem(np.zeros(len(t)), still, truth,
                                                          pose_pairs(every))
    far = truth.copy()
    far[50, 0] = 5e7
    assert "ends 5e+07 m from the next one" in pairing_problem(t, odom, far, pose_pairs(every))


def test_fit_is_bounded_on_hostile_data():
    """Errors of kilometres between consecutive poses: the searches stop at their caps (or
    converge) and give finite parameters, not a hang or a KeyError."""
    from lfcs.localization.motion.fit import fit_odometry

    rng = np.random.default_rng(4)
    t, odom, truth, _ = _walk(rng, n=300)
    truth[::2, :2] += rng.normal(0, 1e4, (150, 2))
    fit = fit_odometry(t, odom, truth, pose_pairs(np.ones(len(t), bool)))
    values = np.array(list(fit.params.model_dump().values()))
    assert np.isfinite(values).all() and np.isfinite(fit.nll)
    assert isinstance(fit.converged, bool)
