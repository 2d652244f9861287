"""Per-cell observability of the pose from the visible map lines (paper 4.3, 5).

For every cell and heading:

* **Beams.**  The sensor's beams (bearings ``-pi + k step``, see
  :class:`~lfcs.audit.sensor.SensorModel`) that fall in a visible portion hit
  its line at range ``d = rho_f / cos(phi - alpha)`` (Eq. 11).  Each beam
  point gets its covariance from :func:`lfcs.noise.point_covariances`
  (Eq. 12) and its terms ``(1, s, s^2) / Q^R`` from
  :func:`lfcs.noise.line_information` (Eqs. 13-18): summed over the beams of
  a portion they are the information matrix ``[[A, -B], [-B, C]]`` of the
  fitted ``(rho, alpha)``, i.e. the inverse of
  :func:`lfcs.noise.line_covariances` of those points.  A beam seen in the
  windows of several headings is counted in each.
* **Observations.**  The beams of one portion inside one scan window are one
  extracted line if there are at least ``min_points`` of them (a portion cut
  by the scan's start and end, for a sensor narrower than 360 degrees, gives
  two lines).
* **Information.**  ``I = sum H^T R^-1 H`` with ``H`` of Eq. 8
  (:func:`lfcs.geometry.lines_to_frame_jacobians`); the expected posterior
  after one scan is ``(P0^-1 + I)^-1`` from the prior ``P0`` -- exactly what
  sequential Kalman updates with the same lines give (the model is linear).
* **Geometric test** (4.3): at least two extracted lines whose directions
  differ by more than ``min_angle_deg`` (parallel lines facing each other, as
  in a corridor, do not count); the rank of ``O`` of Eq. 9.
* **Class**: ``blind`` (no line), ``degenerate`` (lines, test fails: the weak direction
  is the major axis of the posterior position covariance, e.g. a corridor) or ``observable``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import ConfigDict, Field

from lfcs.audit.sensor import SensorModel
from lfcs.audit.visibility import VisiblePortions
from lfcs.geometry import angle_diff, lines_to_frame_jacobians
from lfcs.models import StrictModel
from lfcs.noise import covariance_from_information, line_information, point_covariances

__all__ = ["AuditOptions", "CLASSES", "BLIND", "DEGENERATE", "OBSERVABLE", "Observations",
           "HeadingResults", "portion_observations", "heading_results", "direction_spread",
           "observability_matrix", "observability_rank"]

#: Class names by code.
CLASSES = ("blind", "degenerate", "observable")
BLIND, DEGENERATE, OBSERVABLE = 0, 1, 2


class AuditOptions(StrictModel):
    """What counts as an extracted line, an observable pose and the prior.

    Attributes
    ----------
    min_points : int
        Beams a visible portion needs to be extracted as a line.
    min_angle_deg : float
        Two lines must differ in direction by more than this, degrees.
    prior_std : tuple of 3 floats
        Prior standard deviations of ``(x, y, theta)``: metres, metres, radians.
    occlusion : {"all", "front"}
        See :mod:`lfcs.audit.visibility`.
    map_covariance : bool
        Add each map line's own ``(rho, alpha)`` covariance
        (``LineMap.covariance``, through ``J_line`` of
        :func:`lfcs.geometry.lines_to_frame_jacobians`) to the sensor's, as
        the EKF's innovation covariance does.  Off: the sensor alone.
    """

    model_config = ConfigDict(frozen=True)

    min_points: int = Field(5, ge=2, description="beams per extracted line")
    min_angle_deg: float = Field(15.0, gt=0, le=90, description="degrees between lines")
    prior_std: tuple[float, float, float] = Field(
        (0.5, 0.5, float(np.deg2rad(10.0))), description="prior std of x, y (m), theta (rad)")
    occlusion: str = Field("all", pattern="^(all|front)$")
    map_covariance: bool = Field(False, description="add the map lines' covariance to R")

    def prior(self) -> np.ndarray:
        """The prior covariance ``P0``, shape (3, 3)."""
        return np.diag(np.square(np.asarray(self.prior_std, float)))


@dataclass(frozen=True)
class Observations:
    """Lines the sensor would extract, one row per (portion, heading, piece).

    Attributes
    ----------
    cell, heading, portion, line : ndarray of int, shape (M,)
        ``line`` indexes the map.
    alpha : ndarray, shape (M,)
        Map-frame line angle, radians.
    A, B, C : ndarray, shape (M,)
        Information sums of the fitted ``(rho, alpha)`` (1/m^2, 1/m, 1).
    n_beams : ndarray of int, shape (M,)
    """

    cell: np.ndarray
    heading: np.ndarray
    portion: np.ndarray
    line: np.ndarray
    alpha: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    n_beams: np.ndarray

    def covariances(self) -> np.ndarray:
        """Covariance of each line's ``(rho, alpha)``, shape (M, 2, 2) (inverse of the sums)."""
        return covariance_from_information(self.A, self.B, self.C, on_degenerate="divide")


def _beam_ranges(portions: VisiblePortions, sensor: SensorModel):
    """Grid indices ``[k0, k1)`` of the beams falling in each portion."""
    step = sensor.step
    k0 = np.ceil((portions.phi_start + np.pi) / step).astype(np.int64)
    k1 = np.maximum(np.ceil((portions.phi_end + np.pi) / step).astype(np.int64), k0)
    return k0, k1


def _windows(k0, k1, sensor: SensorModel):
    """Per (portion, heading, shift): beam range [lo, hi) inside the scan window."""
    n = sensor.beams_per_turn
    if sensor.full_circle:
        return k0[:, None, None], k1[:, None, None]
    win = sensor.windows()
    shift = np.arange(-1, 3) * n
    lo = np.maximum(k0[:, None, None], win[None, :, 0, None] + shift)
    hi = np.minimum(k1[:, None, None], win[None, :, 1, None] + shift)
    return lo, np.maximum(hi, lo)


def _window_sums(portions: VisiblePortions, sensor: SensorModel, owner, lo, hi):
    """Information sums ``(A, B, C)`` over the beams ``[lo, hi)`` of portions ``owner``.

    The beams of all windows are generated at once (a beam in the windows of
    two headings is generated twice) and summed per window by
    :func:`lfcs.noise.line_information`.
    """
    count = hi - lo
    total = int(count.sum())
    if total == 0:
        return (np.zeros(count.size),) * 3
    offsets = np.concatenate([[0], np.cumsum(count)])
    k = np.arange(total) - np.repeat(offsets[:-1] - lo, count)
    bearing, points, ranges = _beam_points(portions, sensor, owner, count, k)
    covs = point_covariances(ranges, bearing, sensor.noise)
    return line_information(points, covs, portions.alpha[owner], offsets)


def _beam_points(portions: VisiblePortions, sensor: SensorModel, owner, count, k):
    """Bearings, points and ranges of grid beams ``k`` on the lines of ``owner`` (repeated)."""
    grid = -np.pi + np.arange(2 * sensor.beams_per_turn + 2) * sensor.step
    cos_b, sin_b = np.cos(grid)[k], np.sin(grid)[k]
    alpha = portions.alpha[owner]
    cos_a, sin_a = np.repeat(np.cos(alpha), count), np.repeat(np.sin(alpha), count)
    ranges = np.repeat(portions.rho_f[owner], count) / (cos_b * cos_a + sin_b * sin_a)
    points = np.empty((k.size, 2))
    points[:, 0], points[:, 1] = ranges * cos_b, ranges * sin_b
    return grid[k], points, ranges


def _prefix_window_sums(portions: VisiblePortions, sensor: SensorModel, k0, k1, owner, lo, hi):
    """As :func:`_window_sums`, but each beam is generated once (many headings).

    The window ends cut each portion's beams into pieces; one
    :func:`lfcs.noise.line_information` call sums every piece and a window is
    a difference of the pieces' prefix sums.
    """
    count = k1 - k0
    count = np.where(np.isin(np.arange(len(portions)), owner), count, 0)  # beams of used ones
    offset = np.cumsum(count) - count
    total = int(count.sum())
    every = np.arange(len(portions))
    beam_owner = np.repeat(every, count)
    k = np.arange(total) - offset[beam_owner] + k0[beam_owner]
    bearing, points, ranges = _beam_points(portions, sensor, every, count, k)
    covs = point_covariances(ranges, bearing, sensor.noise)
    a = offset[owner] + lo - k0[owner]
    b = offset[owner] + hi - k0[owner]
    cuts = np.unique(np.concatenate([[0, total], offset, a, b]))
    terms = line_information(points, covs, portions.alpha[beam_owner[cuts[:-1]]], cuts)
    prefix = [np.concatenate([[0.0], np.cumsum(t)]) for t in terms]
    ia, ib = np.searchsorted(cuts, a), np.searchsorted(cuts, b)
    return tuple(t[ib] - t[ia] for t in prefix)


def portion_observations(portions: VisiblePortions, sensor: SensorModel,
                         min_points: int = 5) -> Observations:
    """The lines each heading's scan would extract from the visible portions.

    Parameters
    ----------
    portions : VisiblePortions
    sensor : SensorModel
    min_points : int
        Beams needed for a line.

    Returns
    -------
    Observations
    """
    k0, k1 = _beam_ranges(portions, sensor)
    lo, hi = _windows(k0, k1, sensor)
    keep = (hi - lo) >= min_points
    p, h, _ = np.nonzero(keep)
    lo, hi = lo[keep], hi[keep]
    if sensor.full_circle:
        A, B, C = _window_sums(portions, sensor, p, lo, hi)
    else:
        A, B, C = _prefix_window_sums(portions, sensor, k0, k1, p, lo, hi)
    return Observations(portions.cell[p], h, p, portions.line[p], portions.alpha[p], A, B, C,
                        hi - lo)


def direction_spread(group, alpha, n_groups: int) -> np.ndarray:
    """Largest angle between the directions of two lines of each group.

    Parameters
    ----------
    group : ndarray of int, shape (M,)
    alpha : ndarray, shape (M,)
        Line angles, radians (a line and its reverse are the same direction).
    n_groups : int

    Returns
    -------
    ndarray, shape (n_groups,)
        Radians in ``[0, pi/2]`` (0 for groups of fewer than two lines).
    """
    spread = np.zeros(n_groups)
    if group.size == 0:
        return spread
    doubled = np.mod(2.0 * alpha, 2 * np.pi)
    order = np.lexsort((doubled, group))
    g, t = group[order], doubled[order]
    start = np.searchsorted(g, g, "left")
    size = np.searchsorted(g, g, "right") - start
    key = g * 8.0 + t
    target = np.mod(t + np.pi, 2 * np.pi)
    pos = np.searchsorted(key, g * 8.0 + target)
    far = np.zeros(g.size)
    for cand in (pos, pos - 1):
        j = start + np.mod(cand - start, size)
        gap = np.abs(angle_diff(t[j], t))
        far = np.maximum(far, gap)
    np.maximum.at(spread, g, far / 2.0)
    return spread


def observability_matrix(H_rows, A=None) -> np.ndarray:
    """The observability matrix ``O = [H^T, A^T H^T, (A^T)^2 H^T]`` of Eq. 9.

    Parameters
    ----------
    H_rows : array_like, shape (m, 3)
        Stacked rows of the measurement Jacobians (Eq. 8) of the lines seen.
    A : array_like, shape (3, 3), optional
        Linearised process; default identity (a still robot between scans).

    Returns
    -------
    ndarray, shape (3, 3 m)
    """
    H = np.asarray(H_rows, float).reshape(-1, 3)
    A = np.eye(3) if A is None else np.asarray(A, float)
    return np.hstack([H.T, A.T @ H.T, A.T @ A.T @ H.T])


def observability_rank(gram, A=None, rtol: float = 1e-9) -> np.ndarray:
    """Rank of ``O`` from the Gram matrices ``M = sum h h^T`` of the H rows (batched).

    ``O O^T = sum_k (A^T)^k M A^k`` has the rank of ``O``.

    Parameters
    ----------
    gram : array_like, shape (..., 3, 3)
    A : array_like, shape (3, 3), optional
    rtol : float
        Eigenvalues below ``rtol`` times the largest count as zero.

    Returns
    -------
    ndarray of int, shape (...)
    """
    M = np.asarray(gram, float)
    A = np.eye(3) if A is None else np.asarray(A, float)
    G = M + A.T @ M @ A + A.T @ A.T @ M @ A @ A
    w = np.linalg.eigvalsh(G)
    top = w[..., -1:]
    return np.where(top[..., 0] > 0, (w > rtol * top).sum(-1), 0)


@dataclass(frozen=True)
class HeadingResults:
    """Observability of every (cell, heading).

    Attributes
    ----------
    information : ndarray, shape (C, H, 3, 3)
        Fisher information of ``(x, y, theta)`` from one scan (1/m^2, 1/(m rad), 1/rad^2).
    posterior : ndarray, shape (C, H, 3, 3)
        ``(P0^-1 + I)^-1``.
    n_lines : ndarray of int, shape (C, H)
    spread : ndarray, shape (C, H)
        Largest angle between two extracted lines, radians.
    rank : ndarray of int, shape (C, H)
        Rank of ``O`` (Eq. 9, still robot).
    klass : ndarray of int, shape (C, H)
        Codes of :data:`CLASSES`.
    """

    information: np.ndarray
    posterior: np.ndarray
    n_lines: np.ndarray
    spread: np.ndarray
    rank: np.ndarray
    klass: np.ndarray


def _with_map_covariance(obs: Observations, cells, map_covariance):
    """Information of each line with ``J_line Sigma_map J_line^T`` added to its R.

    ``J_line = [[1, x sin a - y cos a], [0, 1]]`` at the cell (as
    :func:`lfcs.geometry.lines_to_frame_jacobians`, batched over cells).
    """
    xy = np.asarray(cells, float)[obs.cell]
    J = np.zeros((obs.A.size, 2, 2))
    J[:, 0, 0] = J[:, 1, 1] = 1.0
    J[:, 0, 1] = xy[:, 0] * np.sin(obs.alpha) - xy[:, 1] * np.cos(obs.alpha)
    R = obs.covariances() + J @ np.asarray(map_covariance, float)[obs.line] @ J.transpose(0, 2, 1)
    return np.linalg.inv(R)


_UPPER = np.triu_indices(3)  # the 6 distinct entries of a symmetric 3x3


def _accumulate(obs: Observations, n_groups: int, n_headings: int, W=None):
    """Information and H-row Gram matrices summed per (cell, heading): their 6
    distinct entries each, all 12 summed by one sort and ``np.add.reduceat``."""
    group = obs.cell * n_headings + obs.heading
    H, _ = lines_to_frame_jacobians(obs.alpha, (0.0, 0.0, 0.0))
    w00, w01, w11 = ((obs.A, -obs.B, obs.C) if W is None
                     else (W[:, 0, 0], W[:, 0, 1], W[:, 1, 1]))
    i, j = _UPPER
    h0i, h0j, h1i, h1j = H[:, 0, i], H[:, 0, j], H[:, 1, i], H[:, 1, j]
    rows = np.empty((group.size, 12))
    rows[:, :6] = (w00[:, None] * h0i * h0j + w01[:, None] * (h0i * h1j + h1i * h0j)
                   + w11[:, None] * h1i * h1j)                           # H^T W H
    rows[:, 6:] = h0i * h0j + h1i * h1j                                  # H^T H
    sums = np.zeros((n_groups, 12))
    if group.size:
        order = np.argsort(group, kind="stable")
        g = group[order]
        first = np.flatnonzero(np.r_[True, g[1:] != g[:-1]])
        sums[g[first]] = np.add.reduceat(rows[order], first, axis=0)
    full = np.empty((n_groups, 2, 3, 3))
    for k, part in enumerate((sums[:, :6], sums[:, 6:])):
        full[:, k, i, j] = part
        full[:, k, j, i] = part
    return full[:, 0], full[:, 1], group


def heading_results(obs: Observations, n_cells: int, n_headings: int,
                    options: AuditOptions = AuditOptions(), *, cells=None,
                    map_covariance=None) -> HeadingResults:
    """Information, posterior, geometric test and class of every (cell, heading).

    Parameters
    ----------
    obs : Observations
    n_cells, n_headings : int
    options : AuditOptions
    cells : ndarray, shape (n_cells, 2), optional
        Cell positions, metres (needed with ``map_covariance``).
    map_covariance : ndarray, shape (N, 2, 2), optional
        The map's line covariances, used when ``options.map_covariance``.

    Returns
    -------
    HeadingResults
    """
    n_groups = n_cells * n_headings
    W = None
    if options.map_covariance and map_covariance is not None and obs.A.size:
        W = _with_map_covariance(obs, cells, map_covariance)
    info, gram, group = _accumulate(obs, n_groups, n_headings, W)
    n_lines = np.bincount(group, minlength=n_groups)
    spread = direction_spread(group, obs.alpha, n_groups)
    rank = observability_rank(gram)
    passes = (n_lines >= 2) & (spread > np.deg2rad(options.min_angle_deg)) & (rank == 3)
    klass = np.where(n_lines == 0, BLIND, np.where(passes, OBSERVABLE, DEGENERATE))
    posterior = np.linalg.inv(np.linalg.inv(options.prior())[None] + info)
    shape = (n_cells, n_headings)
    return HeadingResults(info.reshape(shape + (3, 3)), posterior.reshape(shape + (3, 3)),
                          n_lines.reshape(shape), spread.reshape(shape), rank.reshape(shape),
                          klass.reshape(shape))
