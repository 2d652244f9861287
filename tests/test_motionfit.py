"""Maximum-likelihood odometry noise: recovers the noise that generated the data."""

import math

import numpy as np
import pytest

from lfcs.localization.motion.fit import consecutive_nees, fit_odometry, nees_band, pose_pairs
from lfcs.localization.motion.odometry import OdometryModel, OdometryParams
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
    assert p.rot_per_rad + p.rot_per_m * 0.5 == pytest.approx(
        true.rot_per_rad + true.rot_per_m * 0.5, rel=0.25)
    nees = consecutive_nees(OdometryModel(p), t, odom, truth, pairs)
    lo, hi = nees_band(len(nees))
    assert lo <= nees.mean() <= hi
    # a model 10x too confident is far outside the band
    small = OdometryParams(**{k: v / 10 for k, v in p.model_dump().items()
                              if k not in ("scale", "drift")})
    assert consecutive_nees(OdometryModel(small), t, odom, truth, pairs).mean() > 5 * hi
