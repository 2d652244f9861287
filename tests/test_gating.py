import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.gating import chi2_cdf, chi2_interval, chi2_quantile, mahalanobis2, mahalanobis2_2x2


def test_two_dof_closed_form():
    assert chi2_quantile(0.95, 2) == pytest.approx(5.991464547107979, rel=1e-12)
    assert chi2_quantile(0.99, 2) == pytest.approx(-2 * math.log(0.01), rel=1e-12)


@pytest.mark.parametrize("p, dof, expected", [
    (0.95, 1, 3.841458820694124), (0.95, 3, 7.814727903251178),
    (0.975, 3, 9.348403604496148), (0.025, 300, 253.9123242),
    (0.975, 300, 349.8744716), (0.5, 7, 6.345811195521517)])
def test_quantiles_known_values(p, dof, expected):
    # reference values: scipy.stats.chi2.ppf
    assert chi2_quantile(p, dof) == pytest.approx(expected, rel=1e-7)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.001, 0.999), st.integers(1, 400))
def test_quantile_inverts_cdf(p, dof):
    assert chi2_cdf(chi2_quantile(p, dof), dof) == pytest.approx(p, abs=1e-9)


def test_interval_is_two_sided():
    lo, hi = chi2_interval(0.95, 3)
    assert chi2_cdf(lo, 3) == pytest.approx(0.025) and chi2_cdf(hi, 3) == pytest.approx(0.975)


def test_bad_probability():
    with pytest.raises(ValueError):
        chi2_quantile(1.0, 2)


def test_mahalanobis_matches_solve():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(50, 2, 2))
    S = A @ A.transpose(0, 2, 1) + 0.1 * np.eye(2)
    nu = rng.normal(size=(50, 2))
    ref = np.einsum("ki,kij,kj->k", nu, np.linalg.inv(S), nu)
    np.testing.assert_allclose(mahalanobis2_2x2(nu, S), ref, rtol=1e-10)
    S3 = np.eye(3) * 4.0
    assert mahalanobis2([2.0, 0.0, 0.0], S3) == pytest.approx(1.0)
    assert mahalanobis2_2x2([1.0, 1.0], np.zeros((2, 2))) == np.inf
