"""Chi-square gates and Mahalanobis distances: the one place for them.

An innovation ``nu`` with covariance ``S`` is accepted by a gate of
probability ``p`` when ``nu^T S^-1 nu <= chi2_quantile(p, dof)``: under the
filter's own Gaussian model a correct association passes with probability
``p``.  For ``dof = 2`` (one line ``(rho, alpha)``) the quantile has the
closed form ``-2 ln(1 - p)``; other degrees of freedom (NEES bands, a scan's
total NIS) use the regularized incomplete gamma function, computed here
without scipy.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from lfcs.models import StrictModel

__all__ = ["chi2_cdf", "chi2_quantile", "chi2_interval", "mahalanobis2", "mahalanobis2_2x2",
           "Chi2GateParams", "Chi2Gate"]


def _lower_gamma_series(a: float, x: float) -> float:
    """Regularized P(a, x) by its power series (good for x < a + 1)."""
    term = total = 1.0 / a
    ap = a
    for _ in range(100000):
        ap += 1.0
        term *= x / ap
        total += term
        if abs(term) < abs(total) * 1e-16:
            break
    return total * math.exp(-x + a * math.log(x) - math.lgamma(a))


def _upper_gamma_fraction(a: float, x: float) -> float:
    """Regularized Q(a, x) by Lentz's continued fraction (good for x >= a + 1)."""
    tiny = 1e-300
    b = x + 1.0 - a
    c = 1.0 / tiny
    d = 1.0 / b
    h = d
    for i in range(1, 100000):
        an = -i * (i - a)
        b += 2.0
        d = an * d + b
        d = tiny if abs(d) < tiny else d
        c = b + an / c
        c = tiny if abs(c) < tiny else c
        d = 1.0 / d
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-16:
            break
    return h * math.exp(-x + a * math.log(x) - math.lgamma(a))


def chi2_cdf(x: float, dof: float) -> float:
    """Cumulative distribution of the chi-square law with ``dof`` degrees of freedom.

    Parameters
    ----------
    x : float
        Value (>= 0).
    dof : float
        Degrees of freedom (> 0).

    Returns
    -------
    float
        ``P(X <= x)``.
    """
    if dof <= 0:
        raise ValueError(f"dof must be positive, not {dof}")
    if x <= 0:
        return 0.0
    if dof == 2:
        return -math.expm1(-0.5 * x)
    a, half = 0.5 * dof, 0.5 * x
    if half < a + 1.0:
        return _lower_gamma_series(a, half)
    return 1.0 - _upper_gamma_fraction(a, half)


def chi2_quantile(p: float, dof: float = 2) -> float:
    """The ``p`` quantile of the chi-square law with ``dof`` degrees of freedom.

    Closed form ``-2 ln(1 - p)`` for 2 dof; otherwise the CDF is inverted by
    bisection to relative precision 1e-12.

    Parameters
    ----------
    p : float
        Probability in ``(0, 1)``.
    dof : float
        Degrees of freedom (> 0).

    Returns
    -------
    float
        ``x`` with ``chi2_cdf(x, dof) = p``.
    """
    if not 0.0 < p < 1.0:
        raise ValueError(f"probability must be in (0, 1), not {p}")
    if dof == 2:
        return -2.0 * math.log1p(-p)
    lo, hi = 0.0, max(1.0, float(dof))
    while chi2_cdf(hi, dof) < p:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if chi2_cdf(mid, dof) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-12 * hi:
            break
    return 0.5 * (lo + hi)


def chi2_interval(probability: float, dof: float) -> tuple[float, float]:
    """Two-sided interval holding a chi-square variable with ``probability``.

    Returns ``(q((1-p)/2), q((1+p)/2))``; divide by ``N`` for the band of an
    average of ``N`` independent terms of ``dof / N`` degrees each (NEES test).
    """
    tail = 0.5 * (1.0 - probability)
    return chi2_quantile(tail, dof), chi2_quantile(1.0 - tail, dof)


def mahalanobis2_2x2(nu, S):
    """Squared Mahalanobis distances of 2-vectors, closed-form 2x2 inverse.

    Parameters
    ----------
    nu : array_like, shape (..., 2)
        Innovations.
    S : array_like, shape (..., 2, 2)
        Symmetric positive definite covariances (broadcast against ``nu``).

    Returns
    -------
    ndarray, shape (...)
        ``nu^T S^-1 nu``; ``inf`` where ``S`` is singular.
    """
    nu = np.asarray(nu, float)
    S = np.asarray(S, float)
    a, b, d = S[..., 0, 0], S[..., 0, 1], S[..., 1, 1]
    u, v = nu[..., 0], nu[..., 1]
    det = a * d - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        out = (d * u * u - 2.0 * b * u * v + a * v * v) / det
    return np.where(det > 0, out, np.inf)


def mahalanobis2(nu, S):
    """Squared Mahalanobis distances ``nu^T S^-1 nu`` of any dimension.

    Parameters
    ----------
    nu : array_like, shape (..., m)
    S : array_like, shape (..., m, m)

    Returns
    -------
    float or ndarray, shape (...)
    """
    nu = np.asarray(nu, float)
    S = np.asarray(S, float)
    if nu.shape[-1] == 2:
        out = mahalanobis2_2x2(nu, S)
    else:
        sol = np.linalg.solve(S, nu[..., None])[..., 0]
        out = np.einsum("...i,...i->...", nu, sol)
    return float(out) if np.ndim(out) == 0 else out


class Chi2GateParams(StrictModel):
    """Parameters of the ``chi2`` observation gate."""

    probability: float = Field(0.99, gt=0, lt=1,
                               description="probability that a correct line passes")
    dof: int = Field(2, ge=1, description="degrees of freedom of the innovation")


class Chi2Gate:
    """The ``chi2`` :class:`~lfcs.components.ObservationGate`.

    Accepts an innovation when ``nu^T S^-1 nu <= threshold`` with
    ``threshold = chi2_quantile(probability, dof)``; the pipeline compares
    the distance with :attr:`threshold` directly (no array creation).
    """

    def __init__(self, params: Chi2GateParams | None = None):
        self.params = params or Chi2GateParams()
        self.threshold = chi2_quantile(self.params.probability, self.params.dof)

    def accept(self, innovation, innovation_cov) -> bool:
        """Whether the innovation ``(m,)`` with covariance ``(m, m)`` passes."""
        return bool(mahalanobis2(innovation, innovation_cov) <= self.threshold)
