"""Correcting power of line features (paper §5 and §6.2).

Theorem 1 (Eq. 10): two sequential EKF updates with observation covariances
``R`` and ``Q`` (same measurement model, no motion in between) leave the
same posterior as one update with ``Z = R (R + Q)^-1 Q``.

The ratio ``R_{j/j1,j2}`` of §6.2 compares one line ``l_j`` (``n`` beams,
distance ``rho_j``, length ``epsilon_j``, lateral displacement ``sigma_j``,
``alpha_j = 0``) with the pair ``l_j1`` (an occluder at ``rho_j1 <= rho_j``
hit by the first ``n1`` of the same beams) and ``l_j2`` (``rho_j2 = rho_j``,
the remaining beams), combined by Eq. 10.  What reproduces Tables 2 and 3
(see ``docs/correcting-power.md``): each line's covariance is the paper's
Eq. 16 *literally*, i.e. expressed at its own centre ``sigma`` (Eq. 18),
and the ratio is ``det R_j / det R_{j1,j2}`` (the product of the
eigenvalue ratios).  The exact covariance at the sensor origin
(:func:`lfcs.noise.line_covariances`) is available as
``formulation="origin"``; it does not reproduce the tables.  The ratio
depends on the noise only through ``sigma_d / sigma_phi``; the printed
tables are matched best near 33 m instead of the stated 11.9 m (see the docs).

All lengths metres, angles radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfcs.noise import (PAPER_NOISE, PolarNoise, covariance_from_information, line_covariances,
                        line_information, point_covariances)
from lfcs.paper.tables import TABLE_ROWS, column_range

__all__ = [
    "combined_covariance",
    "centre_line_covariances",
    "covariance_ratio",
    "ScanGeometry",
    "PAPER_SCAN",
    "TableSampling",
    "FORMULATIONS",
    "MEASURES",
    "triplet_covariances",
    "triplet_ratios",
    "correcting_power_table",
]

FORMULATIONS = ("centre", "origin")
MEASURES = ("det", "area")


def combined_covariance(R, Q):
    """Theorem 1 (Eq. 10): ``Z = R (R + Q)^-1 Q``, batched.

    Parameters
    ----------
    R, Q : array_like, shape (..., m, m)
        Symmetric positive-definite observation covariances.

    Returns
    -------
    ndarray, shape (..., m, m)
        Equal to ``(R^-1 + Q^-1)^-1``; symmetrized against round-off.
    """
    R = np.asarray(R, float)
    Q = np.asarray(Q, float)
    Z = R @ np.linalg.solve(R + Q, Q)
    return 0.5 * (Z + np.swapaxes(Z, -1, -2))


def _centre_from_sums(A, B, C, As, Bs):
    """Eq. 16-18 from ``A, B, C = sum (1, s, s^2)/Q^R`` and ``As, Bs = sum (1, s)/Q^S``."""
    sigma = Bs / As  # Eq. 18
    s_dd = C - 2 * sigma * B + sigma * sigma * A  # sum delta^2 / Q^R
    s_d = B - sigma * A  # sum delta / Q^R
    R = np.empty(np.shape(A) + (2, 2))
    R[..., 0, 0] = 1.0 / A
    R[..., 1, 1] = 1.0 / s_dd
    R[..., 0, 1] = R[..., 1, 0] = -R[..., 0, 0] * R[..., 1, 1] * s_d
    return R


def centre_line_covariances(points, point_covs, alpha, offsets=None):
    """The paper's Eq. 16 literally: ``(rho, alpha)`` covariance at the line centre.

    ``R_rr = (sum 1/Q^R)^-1``, ``R_aa = (sum delta^2/Q^R)^-1`` and
    ``R_ra = -R_rr R_aa sum delta/Q^R`` with ``delta = s - sigma`` about the
    ``1/Q^S``-weighted mean ``sigma`` (Eqs. 17-18).  Unlike
    :func:`lfcs.noise.line_covariances` it omits ``sigma^2 R_aa`` in ``R_rr``.

    Parameters
    ----------
    points : array_like, shape (n, 2)
    point_covs : array_like, shape (n, 2, 2)
    alpha : array_like, shape (K,)
    offsets : array_like of int, shape (K + 1,), optional

    Returns
    -------
    ndarray, shape (K, 2, 2)
        Square metres, metre-radians, square radians.
    """
    p = np.asarray(points, float)
    Q = np.asarray(point_covs, float)
    alpha = np.atleast_1d(np.asarray(alpha, float))
    offsets = np.array([0, p.shape[0]]) if offsets is None else np.asarray(offsets, np.intp)
    A, B, C = line_information(p, Q, alpha, offsets)
    a_pt = np.repeat(alpha, np.diff(offsets))
    c, s = np.cos(a_pt), np.sin(a_pt)
    q_s = Q[:, 0, 0] * s * s - 2 * Q[:, 0, 1] * s * c + Q[:, 1, 1] * c * c  # Eq. 14
    s_coord = -p[:, 0] * s + p[:, 1] * c
    starts = offsets[:-1]
    As = np.add.reduceat(1.0 / q_s, starts)
    Bs = np.add.reduceat(s_coord / q_s, starts)
    return _centre_from_sums(A, B, C, As, Bs)


def covariance_ratio(R_single, R_pair, measure: str = "det"):
    """Ratio of the uncertainty of ``R_single`` to that of ``R_pair``.

    Parameters
    ----------
    R_single, R_pair : array_like, shape (..., 2, 2)
    measure : {"det", "area"}
        ``"det"``: ``det R_single / det R_pair`` (product of the eigenvalue
        ratios; reproduces the paper's tables); ``"area"``: its square root,
        the ratio of the areas of the two covariance ellipses.

    Returns
    -------
    ndarray, shape (...)
        Below 1 when the single line corrects more.
    """
    if measure not in MEASURES:
        raise ValueError(f"measure must be one of {MEASURES}, got {measure!r}")
    ratio = np.linalg.det(R_single) / np.linalg.det(R_pair)
    return np.sqrt(ratio) if measure == "area" else ratio


@dataclass(frozen=True)
class ScanGeometry:
    """The simulated range finder: beams ``angle_min + k increment``, ``k < count``.

    Attributes
    ----------
    angle_min, angle_increment : float
        Radians.
    count : int
    noise : PolarNoise
    """

    angle_min: float
    angle_increment: float
    count: int
    noise: PolarNoise = PAPER_NOISE

    @property
    def bearings(self) -> np.ndarray:
        """Bearings, radians, shape (count,)."""
        return self.angle_min + self.angle_increment * np.arange(self.count)

    def beam_span(self, rho, length, lateral):
        """First and one-past-last beam hitting the segment ``x = rho``, ``|y - lateral| <= length/2``.

        Returns
        -------
        i0, i1 : ndarray of int, broadcast shape
        """
        lo = np.arctan2(np.asarray(lateral) - 0.5 * np.asarray(length), rho)
        hi = np.arctan2(np.asarray(lateral) + 0.5 * np.asarray(length), rho)
        i0 = np.ceil((lo - self.angle_min) / self.angle_increment - 1e-9).astype(np.intp)
        i1 = np.floor((hi - self.angle_min) / self.angle_increment + 1e-9).astype(np.intp) + 1
        return np.clip(i0, 0, self.count), np.clip(i1, 0, self.count)


#: §6.2: 180 degrees at 0.5 degrees (361 beams), sigma_d 26 mm, sigma_phi 0.125 degrees.
PAPER_SCAN = ScanGeometry(-np.pi / 2, np.deg2rad(0.5), 361, PAPER_NOISE)


def _split(n, fraction):
    """``n1 = round(fraction n)`` kept in ``[2, n - 2]`` (each line needs two points)."""
    return np.clip(np.rint(np.asarray(fraction) * n).astype(np.intp), 2, np.maximum(n - 2, 2))


def triplet_covariances(rho, rho1, length, lateral, fraction, *, scan: ScanGeometry = PAPER_SCAN,
                        formulation: str = "centre"):
    """``R_j``, ``R_j1``, ``R_j2`` of one triplet, from explicit scan points.

    The reference (slow, scalar) path: points ``(rho_k, rho_k tan phi)`` of
    the beams hitting ``l_j``; the first ``n1`` beams hit ``l_j1`` at
    ``rho1``.  ``formulation="origin"`` uses :func:`lfcs.noise.line_covariances`.

    Returns
    -------
    tuple of three ndarray (2, 2), or None when ``l_j`` gets fewer than 4 beams.
    """
    i0, i1 = (int(i) for i in scan.beam_span(rho, length, lateral))
    n = i1 - i0
    if n < 4:
        return None
    n1 = int(_split(n, fraction))
    phi = scan.bearings[i0:i1]
    dist = np.where(np.arange(n) < n1, rho1, rho)
    fit = centre_line_covariances if formulation == "centre" else line_covariances
    out = []
    for d_line, sel in ((np.full(n, rho), slice(None)), (dist, slice(0, n1)), (dist, slice(n1, n))):
        r = (d_line / np.cos(phi))[sel]
        pts = np.stack([r * np.cos(phi[sel]), r * np.sin(phi[sel])], axis=-1)
        out.append(fit(pts, point_covariances(r, phi[sel], scan.noise), np.zeros(1))[0])
    return tuple(out)


def _prefix_sums(distances, scan: ScanGeometry):
    """Cumulative ``sum (1, s, s^2)/Q^R`` and ``sum (1, s)/Q^S`` along the beams.

    For each line ``x = d`` (``alpha = 0``), shape ``(U, count + 1, 5)``;
    beams that cannot hit such a line (``cos phi <= 0``) contribute zero.
    """
    phi = scan.bearings
    cos_phi = np.cos(phi)
    hits = cos_phi > 1e-9
    d = np.asarray(distances, float)[:, None]
    ranges = np.where(hits, d / np.where(hits, cos_phi, 1.0), 1.0)
    Q = point_covariances(ranges, np.broadcast_to(phi, ranges.shape), scan.noise)
    s = ranges * np.sin(phi)  # the coordinate along the line (alpha = 0)
    w_r = np.where(hits, 1.0 / Q[..., 0, 0], 0.0)
    w_s = np.where(hits, 1.0 / Q[..., 1, 1], 0.0)
    terms = np.stack([w_r, w_r * s, w_r * s * s, w_s, w_s * s], axis=-1)
    out = np.zeros((d.shape[0], scan.count + 1, 5))
    np.cumsum(terms, axis=1, out=out[:, 1:])
    return out


def _origin_from_sums(A, B, C):
    """Inverse of the information ``[[A, -B], [-B, C]]`` (as :func:`lfcs.noise.line_covariances`)."""
    return covariance_from_information(A, B, C, on_degenerate="divide")


def _covariances_from_sums(S, formulation):
    if formulation == "centre":
        return _centre_from_sums(*np.moveaxis(S, -1, 0))
    return _origin_from_sums(S[..., 0], S[..., 1], S[..., 2])


def triplet_ratios(rho, rho1, length, lateral, fraction, *, scan: ScanGeometry = PAPER_SCAN,
                   formulation: str = "centre", measure: str = "det"):
    """``R_{j/j1,j2}`` of many triplets at once (vectorized, prefix sums over beams).

    Parameters
    ----------
    rho : array_like
        Distance of ``l_j`` and ``l_j2``, metres.
    rho1 : array_like
        Distance of the occluder ``l_j1`` (``<= rho``), metres.
    length, lateral : array_like
        ``epsilon_j`` and ``sigma_j`` of ``l_j``, metres.
    fraction : array_like
        ``n1/n``; ``l_j1`` takes the first ``round(fraction n)`` beams (lowest
        bearings), clipped to ``[2, n - 2]``.
    scan : ScanGeometry
    formulation : {"centre", "origin"}
        Eq. 16 at the line centre (the paper) or the exact covariance at the origin.
    measure : {"det", "area"}
        See :func:`covariance_ratio`.

    Returns
    -------
    ndarray, broadcast shape of the inputs
        ``NaN`` where ``l_j`` gets fewer than 4 beams.
    """
    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {FORMULATIONS}, got {formulation!r}")
    rho, rho1, length, lateral, fraction = np.broadcast_arrays(
        *(np.asarray(v, float) for v in (rho, rho1, length, lateral, fraction)))
    i0, i1 = scan.beam_span(rho, length, lateral)
    n = i1 - i0
    cut = i0 + _split(n, fraction)
    distances, which = np.unique(np.concatenate([rho.ravel(), rho1.ravel()]), return_inverse=True)
    P = _prefix_sums(distances, scan)
    u_j, u_1 = which[: rho.size].reshape(rho.shape), which[rho.size:].reshape(rho.shape)
    R_j = _covariances_from_sums(P[u_j, i1] - P[u_j, i0], formulation)
    R_1 = _covariances_from_sums(P[u_1, cut] - P[u_1, i0], formulation)
    R_2 = _covariances_from_sums(P[u_j, i1] - P[u_j, cut], formulation)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = covariance_ratio(R_j, combined_covariance(R_1, R_2), measure)
    return np.where(n >= 4, ratio, np.nan)


@dataclass(frozen=True)
class TableSampling:
    """Uniform grids (end points included) over which a table cell is averaged.

    Attributes
    ----------
    rho1 : int
        Values of ``rho_j1`` in ``[rho_min, rho_max]``.
    lateral : int
        Values of ``sigma_j`` in ``lateral_range`` (metres).
    fraction : int
        Values of ``n1/n`` in ``fraction_range``.
    """

    rho1: int = 11
    lateral: int = 11
    fraction: int = 7
    lateral_range: tuple = (-5.0, 5.0)
    fraction_range: tuple = (0.2, 0.8)

    @classmethod
    def uniform(cls, samples: int) -> "TableSampling":
        """``samples`` values of every parameter."""
        return cls(samples, samples, samples)


def correcting_power_table(columns, rows=TABLE_ROWS, *, sampling: TableSampling = TableSampling(),
                           scan: ScanGeometry = PAPER_SCAN, formulation: str = "centre",
                           measure: str = "det"):
    """Recompute a table of §6.2: mean ``R_{j/j1,j2}`` per length and distance range.

    Parameters
    ----------
    columns : sequence of str
        Labels ``"rho_max-rho_min"`` (metres), e.g. ``"12-4"``; ``rho_j = rho_j2 = rho_max``.
    rows : sequence of float
        Lengths ``epsilon_j``, metres.
    sampling, scan, formulation, measure
        See :class:`TableSampling` and :func:`triplet_ratios`.

    Returns
    -------
    ndarray, shape (len(rows), len(columns))
    """
    lateral = np.linspace(*sampling.lateral_range, sampling.lateral)
    fraction = np.linspace(*sampling.fraction_range, sampling.fraction)
    length = np.asarray(rows, float)
    table = np.empty((len(length), len(columns)))
    for k, label in enumerate(columns):
        rho_max, rho_min = column_range(label)
        rho1 = np.linspace(rho_min, rho_max, sampling.rho1)
        grid = np.meshgrid(length, rho1, lateral, fraction, indexing="ij")
        ratios = triplet_ratios(rho_max, grid[1], grid[0], grid[2], grid[3], scan=scan,
                                formulation=formulation, measure=measure)
        table[:, k] = np.nanmean(ratios.reshape(len(length), -1), axis=1)
    return table
