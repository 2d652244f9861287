"""Mahalanobis nearest-neighbour association of observed lines with map lines.

For every observed line ``l_j`` (sensor frame) the map line ``m_i`` at the
smallest squared Mahalanobis distance ``nu^T S^-1 nu`` is chosen (Sec. 4.2 of
the paper), among the candidates that pass three checks:

facing side
    the sensor is on the free side of the map face (``rho_f > 0`` in the
    predicted sensor frame): a face seen from behind never matches, so the
    two faces of a thin wall are never confused;
overlap
    the observed segment placed in the map by the predicted pose lies within
    ``max_distance`` metres of the map line (both endpoints) and its
    projection on the map line overlaps the map segment (a gap up to
    ``overlap_tolerance`` metres is allowed);
validation gate
    ``d^2 <= chi2_quantile(probability, 2)``.

The innovation covariance uses both covariances:
``S = H P H^T + J Sigma_map J^T + R_obs`` (``H``, ``J`` from
:func:`lfcs.geometry.lines_to_frame_jacobians`).

A uniform grid over the map segments is the spatial index: a scan only looks
at the segments in the cells around its placed observed segments, so a
10,000-line map costs little more per scan than a 100-line one.  Every
observed x candidate pair is evaluated at once with numpy.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import Field

from lfcs.features import ObservedLines
from lfcs.gating import chi2_quantile
from lfcs.geometry import wrap_angle
from lfcs.linemap import LineMap
from lfcs.models import StrictModel

__all__ = ["MatcherParams", "SegmentGrid", "PreparedMap", "MahalanobisMatcher", "pair_scores"]


class MatcherParams(StrictModel):
    """Parameters of the ``mahalanobis-nn`` matcher."""

    probability: float = Field(0.99, gt=0, lt=1,
                               description="validation gate: chi-square 2-dof probability")
    overlap_tolerance: float = Field(0.3, ge=0, description="allowed gap along the line, metres")
    max_distance: float = Field(1.5, gt=0,
                                description="max distance of the placed segment from the map line, metres")
    index: Literal["grid", "brute"] = Field("grid", description="spatial index of the map")
    cell_size: float | None = Field(None, gt=0, description="grid cell, metres (default: auto)")


@dataclass(frozen=True)
class SegmentGrid:
    """Uniform grid over segments: CSR lists of the segments whose box meets each cell.

    Attributes
    ----------
    origin : ndarray, shape (2,)
        Lower-left corner, metres.
    cell : float
        Cell side, metres.
    shape : tuple of int
        ``(ny, nx)`` cells.
    offsets : ndarray of int, shape (ny * nx + 1,)
        Row-major cell ``c`` holds ``items[offsets[c]:offsets[c + 1]]``.
    items : ndarray of int
        Segment indices.
    """

    origin: np.ndarray
    cell: float
    shape: tuple
    offsets: np.ndarray
    items: np.ndarray

    @classmethod
    def build(cls, start, end, cell: float | None = None) -> "SegmentGrid":
        """Index segments ``start -> end`` (each (N, 2), metres)."""
        lo = np.minimum(start, end)
        hi = np.maximum(start, end)
        origin = lo.min(axis=0) if len(lo) else np.zeros(2)
        span = (hi.max(axis=0) - origin) if len(lo) else np.ones(2)
        if cell is None:  # about 2 segments a cell, within [0.5, 10] m
            area = max(float(span[0] * span[1]), 1.0)
            cell = float(np.clip(math.sqrt(2.0 * area / max(len(lo), 1)), 0.5, 10.0))
        nx, ny = (int(v) for v in np.floor(span / cell).astype(int) + 1)
        i0 = np.floor((lo - origin) / cell).astype(np.intp)
        i1 = np.floor((hi - origin) / cell).astype(np.intp)
        counts_x, counts_y = i1[:, 0] - i0[:, 0] + 1, i1[:, 1] - i0[:, 1] + 1
        seg = np.repeat(np.arange(len(lo)), counts_x * counts_y)
        first = np.repeat(np.cumsum(counts_x * counts_y) - counts_x * counts_y, counts_x * counts_y)
        k = np.arange(seg.size) - first
        cx = i0[seg, 0] + k % counts_x[seg]
        cy = i0[seg, 1] + k // counts_x[seg]
        cells = cy * nx + cx
        order = np.argsort(cells, kind="stable")
        offsets = np.searchsorted(cells[order], np.arange(nx * ny + 1))
        return cls(np.asarray(origin, float), float(cell), (ny, nx), offsets, seg[order])

    def query_box(self, lo, hi) -> np.ndarray:
        """Sorted unique indices of segments in cells meeting the box ``[lo, hi]`` (metres)."""
        ny, nx = self.shape
        i0 = np.floor((np.asarray(lo) - self.origin) / self.cell).astype(np.intp)
        i1 = np.floor((np.asarray(hi) - self.origin) / self.cell).astype(np.intp)
        x0, y0 = max(int(i0[0]), 0), max(int(i0[1]), 0)
        x1, y1 = min(int(i1[0]), nx - 1), min(int(i1[1]), ny - 1)
        if x0 > x1 or y0 > y1:
            return np.zeros(0, np.intp)
        rows = np.arange(y0, y1 + 1) * nx
        begin, stop = self.offsets[rows + x0], self.offsets[rows + x1 + 1]
        counts = stop - begin
        total = int(counts.sum())
        if total == 0:
            return np.zeros(0, np.intp)
        idx = np.arange(total) + np.repeat(begin - (np.cumsum(counts) - counts), counts)
        return np.unique(self.items[idx])


@dataclass(frozen=True)
class PreparedMap:
    """A map ready for matching.

    Attributes
    ----------
    table : ndarray, shape (M, 8)
        Per line ``rho, along_lo, along_hi, alpha, Sigma_rr, Sigma_ra, Sigma_aa``
        and a spare zero column (one gather per scan).
    axes : ndarray, shape (2, 2 M)
        ``[[cos a, -sin a], [sin a, cos a]]`` per line: a point times ``axes``
        gives its coordinate across (``u``) and along (``v``) each line.
    grid : SegmentGrid or None
    """

    table: np.ndarray
    axes: np.ndarray
    grid: SegmentGrid | None
    columns: tuple = ()     # the map and grid arguments of the compiled kernel

    def __len__(self) -> int:
        return int(self.table.shape[0])


def prepare_map(linemap: LineMap, index: str = "grid", cell: float | None = None) -> PreparedMap:
    """Precompute what matching needs from ``linemap``."""
    c, s = np.cos(linemap.alpha), np.sin(linemap.alpha)
    # coordinate along v = (-sin a, cos a), as lfcs.geometry.project_on_line
    a0 = -linemap.start[:, 0] * s + linemap.start[:, 1] * c
    a1 = -linemap.end[:, 0] * s + linemap.end[:, 1] * c
    cov = linemap.covariance
    table = np.column_stack([linemap.rho, np.minimum(a0, a1), np.maximum(a0, a1), linemap.alpha,
                             cov[:, 0, 0], cov[:, 0, 1], cov[:, 1, 1], np.zeros(len(c))])
    axes = np.stack([np.concatenate([c, -s]), np.concatenate([s, c])])
    grid = SegmentGrid.build(linemap.start, linemap.end, cell) if index == "grid" else None
    # kernel arguments: the map table with cos/sin, grid geometry, grid lists
    kernel_map = np.ascontiguousarray(np.column_stack([table[:, :7], c, s]))
    if grid is None:
        geometry = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
        lists = (np.zeros(1, np.intp), np.zeros(0, np.intp))
    else:
        geometry = np.array([1.0, grid.origin[0], grid.origin[1], grid.cell, grid.shape[1],
                             grid.shape[0]])
        lists = (grid.offsets.astype(np.intp), grid.items.astype(np.intp))
    return PreparedMap(table, axes, grid, (kernel_map, geometry, *lists))


def pair_scores(pm: PreparedMap, cand, observed: ObservedLines, pose, pose_cov,
                overlap_tolerance: float, max_distance: float):
    """Squared Mahalanobis distances of every observed x candidate pair.

    Parameters
    ----------
    pm : PreparedMap
    cand : ndarray of int, shape (C,)
        Candidate map lines.
    observed : ObservedLines
        K lines, sensor frame.
    pose : array_like, shape (3,)
        Predicted sensor pose in the map.
    pose_cov : array_like, shape (3, 3)
        Its covariance.
    overlap_tolerance, max_distance : float
        Metres, see the module docstring.

    Returns
    -------
    ndarray, shape (K, C)
        ``d^2``; ``inf`` for pairs failing the facing or overlap check.
    """
    x, y, th = (float(v) for v in pose)
    P = np.asarray(pose_cov, float)
    k, n = len(observed), cand.shape[0]
    rho, a_lo, a_hi, alpha, c_rr, c_ra, c_aa, _ = pm.table[cand].T
    axes = pm.axes[:, np.concatenate([cand, cand + len(pm)])]       # (2, 2C)
    # row 0: the sensor position; then every observed endpoint placed in the map
    pts = np.empty((2 * k + 1, 2))
    pts[0] = x, y
    pts[1:] = _placed_endpoints(observed, x, y, th)
    proj = pts @ axes                                                # (2K+1, 2C)
    rho_f = rho - proj[0, :n]                                        # Eq. 7 in the sensor frame
    across = np.abs(rho - proj[1:, :n]).reshape(k, 2, n).max(axis=1)
    along = proj[1:, n:].reshape(k, 2, n)
    gap = np.maximum(along.min(axis=1), a_lo) - np.minimum(along.max(axis=1), a_hi)
    c, s = axes[0, :n], axes[1, :n]
    # S = H P H^T + J Sigma J^T + R, H = [[-c, -s, 0], [0, 0, -1]], j = x s - y c
    j = -proj[0, n:]
    m00 = c * c * P[0, 0] + 2 * c * s * P[0, 1] + s * s * P[1, 1] + c_rr + 2 * j * c_ra + j * j * c_aa
    m01 = c * P[0, 2] + s * P[1, 2] + c_ra + j * c_aa
    R = observed.covariance.reshape(k, 4)
    s00 = m00 + R[:, 0:1]
    s01 = m01 + R[:, 1:2]
    s11 = (P[2, 2] + c_aa) + R[:, 3:4]
    nu0 = observed.rho[:, None] - rho_f
    nu1 = wrap_angle(observed.alpha[:, None] - alpha + th)
    det = s00 * s11 - s01 * s01
    with np.errstate(divide="ignore", invalid="ignore"):
        d2 = (s11 * nu0 * nu0 - 2 * s01 * nu0 * nu1 + s00 * nu1 * nu1) / det
    ok = (rho_f > 0) & (across <= max_distance) & (gap <= overlap_tolerance) & (det > 0)
    return np.where(ok, d2, np.inf)


def _placed_endpoints(observed: ObservedLines, x, y, th):
    """Observed segment endpoints in the map frame, shape (2K, 2): start_0, end_0, ..."""
    pts = np.concatenate([observed.start, observed.end], axis=1).reshape(-1, 2)
    c, s = math.cos(th), math.sin(th)
    return pts @ np.array([[c, s], [-s, c]]) + (x, y)


class MahalanobisMatcher:
    """The ``mahalanobis-nn`` :class:`~lfcs.components.Matcher`.

    ``match`` takes the predicted **sensor** pose in the map and its (3, 3)
    covariance and returns ``(obs_index, map_index)``: for each observed line
    that has a valid candidate, the one at minimum Mahalanobis distance.
    """

    def __init__(self, params: MatcherParams | None = None):
        self.params = params or MatcherParams()
        self.threshold = chi2_quantile(self.params.probability, 2)

    def prepare(self, linemap: LineMap) -> PreparedMap:
        """Precompute line arrays and the grid index of ``linemap``."""
        return prepare_map(linemap, self.params.index, self.params.cell_size)

    def candidates(self, pm: PreparedMap, observed: ObservedLines, pose) -> np.ndarray:
        """Map lines near the placed observed segments (all of them without a grid)."""
        if pm.grid is None:
            return np.arange(len(pm))
        x, y, th = (float(v) for v in pose)
        ends = _placed_endpoints(observed, x, y, th)
        margin = self.params.max_distance + self.params.overlap_tolerance
        return pm.grid.query_box(ends.min(axis=0) - margin, ends.max(axis=0) + margin)

    def match(self, prepared: PreparedMap, observed: ObservedLines, pose, pose_cov):
        """Nearest valid map line of each observed line (compiled kernel).

        The kernel is :func:`lfcs.kernels.matching.match_kernel`.

        Returns
        -------
        obs_index, map_index : ndarray of int, shape (m,)
        """
        if len(observed) == 0 or len(prepared) == 0:
            empty = np.zeros(0, np.intp)
            return empty, empty
        p = self.params
        state = np.empty(15)
        state[:3] = pose[0], pose[1], pose[2]
        state[3:12] = np.asarray(pose_cov, float).reshape(9)
        state[12:] = p.overlap_tolerance, p.max_distance, self.threshold
        return _match_kernel()(*prepared.columns, observed.rho, observed.alpha,
                               observed.covariance, observed.start, observed.end, state)

    def match_numpy(self, prepared: PreparedMap, observed: ObservedLines, pose, pose_cov):
        """Reference implementation of :meth:`match` with numpy (same result)."""
        empty = np.zeros(0, np.intp)
        if len(observed) == 0 or len(prepared) == 0:
            return empty, empty
        cand = self.candidates(prepared, observed, pose)
        if cand.size == 0:
            return empty, empty
        d2 = pair_scores(prepared, cand, observed, pose, pose_cov,
                         self.params.overlap_tolerance, self.params.max_distance)
        best = np.argmin(d2, axis=1)
        rows = np.arange(d2.shape[0])
        keep = d2[rows, best] <= self.threshold
        return rows[keep], cand[best[keep]]


@functools.cache
def _match_kernel():
    """:func:`lfcs.kernels.matching.match_kernel`, imported (with numba) on first use."""
    from lfcs.kernels.matching import match_kernel

    return match_kernel
