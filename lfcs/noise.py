"""The range-sensor noise model: the one place for it.

Each beam measures range ``d`` at bearing ``phi`` with independent Gaussian
errors of standard deviations ``sigma_range`` (metres) and ``sigma_bearing``
(radians).  A point ``q = d (cos phi, sin phi)`` (Eq. 11) then has the
first-order covariance ``Q = J diag(sigma_d^2, d^2 sigma_phi^2) J^T`` (Eq. 12).

A line fitted to points has the covariance of its ``(rho, alpha)``
(Eqs. 13-18, after Pfister et al.): in the frame ``RS`` rotated by ``alpha``
(``R`` along ``u``, ``S`` along the line) each point's variance across the
line is ``Q^R`` (Eq. 14) and its coordinate along it ``s``.  The residual
model ``r = rho + d_rho - s d_alpha`` gives the information matrix
``sum (1/Q^R) [[1, -s], [-s, s^2]]`` whose inverse is the covariance.  With
``delta = s - sigma`` about the weighted mean ``sigma`` (Eqs. 17-18) this is
``R_aa = 1 / sum(delta^2 / Q^R)`` and ``R_rr = 1 / sum(1/Q^R) + sigma^2 R_aa``:
the paper's Eq. 16 is the same matrix expressed at the line's centre.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

__all__ = [
    "PolarNoise",
    "PAPER_NOISE",
    "point_covariances",
    "point_variance_along",
    "line_covariances",
    "line_information",
    "covariance_from_information",
    "covariance_ellipse",
]


class PolarNoise(BaseModel):
    """Per-beam polar noise of a range sensor.

    Attributes
    ----------
    sigma_range : float
        Standard deviation of range, metres (paper: 26 mm).
    sigma_bearing : float
        Standard deviation of bearing, radians (paper: 0.125 deg).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)

    sigma_range: float = Field(0.026, gt=0, description="range std, metres")
    sigma_bearing: float = Field(
        float(np.deg2rad(0.125)), ge=0, description="bearing std, radians"
    )


PAPER_NOISE = PolarNoise()


def point_covariances(ranges, bearings, noise: PolarNoise = PAPER_NOISE):
    """Cartesian covariances of scan points (Eq. 12).

    Parameters
    ----------
    ranges, bearings : array_like, shape (n,)
        Metres and radians, sensor frame.
    noise : PolarNoise

    Returns
    -------
    ndarray, shape (n, 2, 2)
        Covariance of each point, square metres.
    """
    d = np.asarray(ranges, float)
    phi = np.asarray(bearings, float)
    c, s = np.cos(phi), np.sin(phi)
    var_d = noise.sigma_range**2
    var_t = (d * noise.sigma_bearing) ** 2
    Q = np.empty(d.shape + (2, 2))
    Q[..., 0, 0] = var_d * c * c + var_t * s * s
    Q[..., 1, 1] = var_d * s * s + var_t * c * c
    Q[..., 0, 1] = Q[..., 1, 0] = (var_d - var_t) * c * s
    return Q


def point_variance_along(ranges, cos_to_beam, noise: PolarNoise = PAPER_NOISE):
    """Variance of scan points along a unit direction (the projection of Eq. 12).

    Parameters
    ----------
    ranges : array_like, shape (...)
        Metres.
    cos_to_beam : array_like, shape (...)
        Cosine of the angle between the direction and the beam.
    noise : PolarNoise

    Returns
    -------
    ndarray, shape (...)
        ``sigma_d^2 c^2 + (d sigma_phi)^2 (1 - c^2)``, square metres.
    """
    d, c2 = np.asarray(ranges, float), np.square(np.asarray(cos_to_beam, float))
    return noise.sigma_range ** 2 * c2 + (d * noise.sigma_bearing) ** 2 * (1.0 - c2)


def line_information(points, point_covs, alpha, offsets=None):
    """Sums ``(A, B, C) = sum (1, s, s^2) / Q^R`` over each line's points.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Points of all lines, concatenated, metres.
    point_covs : array_like, shape (n, 2, 2)
    alpha : array_like, shape (K,)
        Each line's angle, radians.
    offsets : array_like of int, shape (K + 1,), optional
        Line ``k`` owns points ``offsets[k]:offsets[k+1]``; default one line.

    Returns
    -------
    A, B, C : ndarray, shape (K,)
        ``1/m^2``, ``1/m`` and dimensionless sums.
    """
    p = np.asarray(points, float)
    Q = np.asarray(point_covs, float)
    alpha = np.atleast_1d(np.asarray(alpha, float))
    if offsets is None:
        offsets = np.array([0, p.shape[0]])
    offsets = np.asarray(offsets, dtype=np.intp)
    counts = np.diff(offsets)
    a_pt = np.repeat(alpha, counts)
    c, s = np.cos(a_pt), np.sin(a_pt)
    q_r = Q[:, 0, 0] * c * c + 2 * Q[:, 0, 1] * c * s + Q[:, 1, 1] * s * s  # Eq. 14
    s_coord = -p[:, 0] * s + p[:, 1] * c
    w = 1.0 / q_r
    starts = offsets[:-1]
    A = np.add.reduceat(w, starts)
    B = np.add.reduceat(w * s_coord, starts)
    C = np.add.reduceat(w * s_coord * s_coord, starts)
    return A, B, C


def line_covariances(points, point_covs, alpha, offsets=None):
    """Covariances of ``(rho, alpha)`` of lines fitted to points (Eqs. 13-18).

    Parameters
    ----------
    points, point_covs, alpha, offsets
        As in :func:`line_information`.

    Returns
    -------
    ndarray, shape (K, 2, 2)
        ``[[var_rho, cov], [cov, var_alpha]]`` in metres and radians.
        Lines with fewer than two distinct points get ``inf`` variances.
    """
    return covariance_from_information(*line_information(points, point_covs, alpha, offsets))


def covariance_from_information(A, B, C, *, on_degenerate: str = "inf"):
    """Covariance of ``(rho, alpha)`` from the sums of :func:`line_information`.

    The inverse of the information ``[[A, -B], [-B, C]]``, batched over any
    leading shape.

    Parameters
    ----------
    A, B, C : array_like, same shape (...)
    on_degenerate : {"inf", "divide"}
        ``"inf"``: a (near-)singular information gives ``inf`` variances and a
        zero covariance; ``"divide"``: plain division (callers that never pass
        degenerate lines).

    Returns
    -------
    ndarray, shape (..., 2, 2)
    """
    A, B, C = (np.asarray(v, float) for v in (A, B, C))
    det = A * C - B * B
    R = np.empty(A.shape + (2, 2))
    if on_degenerate == "divide":
        R[..., 0, 0], R[..., 1, 1] = C / det, A / det
        R[..., 0, 1] = R[..., 1, 0] = B / det
        return R
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(det > 1e-12 * np.maximum(A * C, 1e-300), 1.0 / det, np.inf)
    R[..., 0, 0] = C * inv
    R[..., 1, 1] = A * inv
    R[..., 0, 1] = R[..., 1, 0] = np.where(np.isfinite(inv), B * inv, 0.0)
    return R


def covariance_ellipse(cov, sigmas: float = 2.0, samples: int = 64) -> np.ndarray:
    """Points of the ``sigmas`` ellipse of a 2x2 covariance, centred at 0.

    Parameters
    ----------
    cov : array_like, shape (2, 2)
        Covariance (e.g. of a position, m²).
    sigmas : float
        Scale (2: the 2-sigma ellipse).
    samples : int
        Points; the first and the last coincide (a closed curve).

    Returns
    -------
    ndarray, shape (samples, 2)
    """
    evals, evecs = np.linalg.eigh(np.asarray(cov, float))
    t = np.linspace(0, 2 * np.pi, samples)
    circle = np.stack([np.cos(t), np.sin(t)], 1) * sigmas * np.sqrt(np.maximum(evals, 0))
    return circle @ evecs.T
