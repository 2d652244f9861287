"""Global re-localization from the map: pose hypotheses from pairs of lines.

Two observed lines that are not parallel fix the sensor pose against two map
lines: the angle between them must agree (oriented lines, so a face seen
from the wrong side never pairs), ``theta`` is their angle difference and
``(x, y)`` solves the two line equations of Eq. 7,
``rho_obs = rho_map - x cos(alpha_map) - y sin(alpha_map)``.  Every pair of
long observed lines is tried against every pair of map lines of compatible
angle and length whose placed segments overlap the map segments; the
hypotheses are then scored on the **whole** scan by :class:`MapScorer` (the
fraction of scan points within ``hit_distance`` of a map face), and the best
few distinct ones kept.  :mod:`lfcs.localization.recovery.recover` confirms them
over several scans.

Pure numerics: arrays and maps in, arrays out.  Units metres and radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydantic import Field

from lfcs.features import ObservedLines
from lfcs.geometry import project_on_line, segment_lengths, wrap_angle
from lfcs.linemap import LineMap
from lfcs.models import StrictModel

__all__ = ["RelocalizeParams", "MapScorer", "neighbour_pairs", "pair_hypotheses",
           "distinct_best", "relocalize"]


class RelocalizeParams(StrictModel):
    """Parameters of global re-localization (``[recovery.relocalize]``)."""

    min_line_length: float = Field(0.8, gt=0, description="shortest observed line used, metres")
    max_observed_lines: int = Field(6, ge=2, description="longest observed lines paired")
    min_pair_angle_deg: float = Field(30.0, gt=0, le=90,
                                      description="smallest angle between paired lines")
    angle_tolerance_deg: float = Field(4.0, gt=0, le=30,
                                       description="observed vs map angle difference")
    overlap_tolerance: float = Field(0.5, ge=0,
                                     description="allowed gap along a map segment, metres")
    resolution: float = Field(0.05, gt=0, description="scoring grid cell, metres")
    hit_distance: float = Field(0.1, gt=0, description="a point this close to a face hits")
    keep: int = Field(20, ge=1, description="distinct hypotheses kept")
    separation: float = Field(0.5, gt=0, description="hypotheses closer than this (metres) "
                              "and separation_deg are one")
    separation_deg: float = Field(15.0, gt=0)
    max_pair_distance: float = Field(20.0, gt=0, description="map lines paired only when "
                                     "their boxes are this close, metres")


@dataclass(frozen=True)
class MapScorer:
    """The cells of the plane within ``hit_distance`` of a map face (sparse).

    Only cells near faces are stored (sorted integer keys), so memory grows
    with the length of the walls, not with the area the map spans.

    Attributes
    ----------
    keys : ndarray of int64, shape (n,)
        Sorted ``row * STRIDE + col`` of the hit cells, relative to ``origin``.
    origin : tuple of float
        Lower-left corner, metres.
    resolution : float
        Cell side, metres.
    """

    keys: np.ndarray
    origin: tuple
    resolution: float

    STRIDE = 1 << 31

    @classmethod
    def build(cls, linemap: LineMap, resolution: float = 0.05,
              hit_distance: float = 0.1) -> "MapScorer":
        """Sample every face each half cell and mark the cells within ``hit_distance``."""
        start, end = np.asarray(linemap.start, float), np.asarray(linemap.end, float)
        r = int(math.ceil(hit_distance / resolution))
        if len(start) == 0:
            return cls(np.zeros(0, np.int64), (0.0, 0.0), float(resolution))
        origin = np.minimum(start.min(axis=0), end.min(axis=0)) - (r + 2) * resolution
        count = np.ceil(segment_lengths(start, end) / (0.5 * resolution)).astype(np.int64) + 1
        seg = np.repeat(np.arange(len(start)), count)
        t = (np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)) / np.maximum(
            count[seg] - 1, 1)
        pts = start[seg] + t[:, None] * (end[seg] - start[seg])
        cells = np.unique(cls._keys(pts, origin, resolution))
        dy, dx = np.mgrid[-r:r + 1, -r:r + 1]
        disk = (dy * cls.STRIDE + dx)[dx * dx + dy * dy <= r * r]
        keys = np.unique((cells[:, None] + disk[None, :]).ravel())
        return cls(keys, (float(origin[0]), float(origin[1])), float(resolution))

    @classmethod
    def _keys(cls, pts, origin, resolution):
        col = np.floor((pts[..., 0] - origin[0]) / resolution).astype(np.int64)
        row = np.floor((pts[..., 1] - origin[1]) / resolution).astype(np.int64)
        ok = (col >= 0) & (col < cls.STRIDE) & (row >= 0)
        return np.where(ok, row * cls.STRIDE + col, -1)

    def score(self, points, poses, chunk: int = 4096) -> np.ndarray:
        """Fraction of ``points`` (N, 2, sensor frame) hitting a face, per pose (H, 3)."""
        pts = np.asarray(points, float).reshape(-1, 2)
        poses = np.asarray(poses, float).reshape(-1, 3)
        out = np.zeros(len(poses))
        if len(pts) == 0 or len(self.keys) == 0:
            return out
        for lo in range(0, len(poses), chunk):
            placed = _place(pts, poses[lo:lo + chunk])
            q = self._keys(placed, self.origin, self.resolution)
            at = np.minimum(np.searchsorted(self.keys, q), len(self.keys) - 1)
            out[lo:lo + chunk] = ((self.keys[at] == q) & (q >= 0)).mean(axis=1)
        return out


def neighbour_pairs(linemap: LineMap, max_distance: float):
    """Ordered pairs ``(i, j)``, ``i != j``, of map lines whose boxes are within ``max_distance``.

    Sorted by the angle between them, ``wrap(alpha_i - alpha_j)``, so that
    :func:`pair_hypotheses` looks only at the pairs of the right angle.
    Candidates come from a :class:`lfcs.localization.matching.nearest.SegmentGrid` of the map, so
    a map spanning several buildings does not pair lines across them.

    Returns
    -------
    i, j : ndarray of int, shape (n,)
    """
    from lfcs.localization.matching.nearest import SegmentGrid

    start, end = np.asarray(linemap.start, float), np.asarray(linemap.end, float)
    if len(start) < 2:
        return np.zeros(0, np.intp), np.zeros(0, np.intp)
    lo, hi = np.minimum(start, end), np.maximum(start, end)
    if len(start) <= 2048:                     # small map: one dense box test
        i, j = np.nonzero(np.all((lo[None, :] <= hi[:, None] + max_distance)
                                 & (hi[None, :] >= lo[:, None] - max_distance), axis=2))
    else:
        grid = SegmentGrid.build(start, end, max(max_distance, 0.5))
        parts = [grid.query_box(lo[k] - max_distance, hi[k] + max_distance)
                 for k in range(len(start))]
        i = np.repeat(np.arange(len(start)), [len(q) for q in parts])
        j = np.concatenate(parts)
        near = np.all((lo[j] <= hi[i] + max_distance) & (hi[j] >= lo[i] - max_distance), axis=1)
        i, j = i[near], j[near]
    keep = i != j
    i, j = i[keep].astype(np.intp), j[keep].astype(np.intp)
    order = np.argsort(wrap_angle(linemap.alpha[i] - linemap.alpha[j]), kind="stable")
    return i[order], j[order]


def _observed_pairs(observed: ObservedLines, params: RelocalizeParams):
    """Index pairs ``(a, b)`` of long, non-parallel observed lines, longest first."""
    lengths = observed.lengths
    idx = np.flatnonzero(lengths >= params.min_line_length)
    idx = idx[np.argsort(-lengths[idx], kind="stable")][:params.max_observed_lines]
    min_sin = math.sin(math.radians(params.min_pair_angle_deg))
    pairs = [(a, b) for n, a in enumerate(idx) for b in idx[n + 1:]
             if abs(math.sin(observed.alpha[a] - observed.alpha[b])) >= min_sin]
    return pairs


def _angle_window(sorted_angles, centre, tol):
    """Indices of ``sorted_angles`` (in ``[-pi, pi)``) within ``tol`` of ``centre``, wrapped."""
    lo, hi = centre - tol, centre + tol
    windows = [(lo, hi)]
    if lo < -math.pi:
        windows = [(-math.pi, hi), (lo + 2 * math.pi, math.pi)]
    elif hi >= math.pi:
        windows = [(lo, math.pi), (-math.pi, hi - 2 * math.pi)]
    parts = [np.arange(np.searchsorted(sorted_angles, w0, "left"),
                       np.searchsorted(sorted_angles, w1, "right")) for w0, w1 in windows]
    return np.concatenate(parts)


def _place(points, poses):
    """Sensor-frame ``points`` (P, 2) placed at each of ``poses`` (n, 3): shape (n, P, 2)."""
    c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])
    px, py = points[:, 0], points[:, 1]
    return np.stack([poses[:, 0:1] + c * px - s * py, poses[:, 1:2] + s * px + c * py], -1)


def _overlaps(linemap: LineMap, m, ends, tol):
    """Whether placed observed segments ``ends`` (n, 2, 2) overlap map segments ``m`` (n,)."""
    a0 = project_on_line(linemap.start[m], linemap.rho[m], linemap.alpha[m])
    a1 = project_on_line(linemap.end[m], linemap.rho[m], linemap.alpha[m])
    u0 = project_on_line(ends[:, 0], linemap.rho[m], linemap.alpha[m])
    u1 = project_on_line(ends[:, 1], linemap.rho[m], linemap.alpha[m])
    gap = (np.maximum(np.minimum(u0, u1), np.minimum(a0, a1))
           - np.minimum(np.maximum(u0, u1), np.maximum(a0, a1)))
    return gap <= tol


def pair_hypotheses(observed: ObservedLines, linemap: LineMap,
                    params: RelocalizeParams | None = None, pairs=None) -> np.ndarray:
    """Sensor poses placing two observed lines on two map lines.

    Parameters
    ----------
    observed : ObservedLines
        Sensor frame.
    linemap : LineMap
        Map frame.
    params : RelocalizeParams, optional
    pairs : tuple of ndarray, optional
        :func:`neighbour_pairs` of ``linemap`` (computed when omitted).

    Returns
    -------
    ndarray, shape (n, 3)
        Candidate sensor poses ``(x, y, theta)`` in the map.
    """
    p = params or RelocalizeParams()
    if len(linemap) < 2:
        return np.zeros((0, 3))
    tol = math.radians(p.angle_tolerance_deg)
    m_len = segment_lengths(linemap.start, linemap.end)
    pi, pj = neighbour_pairs(linemap, p.max_pair_distance) if pairs is None else pairs
    d_map = wrap_angle(linemap.alpha[pi] - linemap.alpha[pj])           # sorted
    out = []
    for a, b in _observed_pairs(observed, p):
        d_obs = wrap_angle(observed.alpha[a] - observed.alpha[b])
        rows = _angle_window(d_map, d_obs, tol)
        i, j = pi[rows], pj[rows]
        keep = (m_len[i] >= 0.5 * observed.lengths[a]) & (m_len[j] >= 0.5 * observed.lengths[b])
        i, j = i[keep], j[keep]
        if i.size == 0:
            continue
        th = wrap_angle(linemap.alpha[i] - observed.alpha[a]
                        + 0.5 * wrap_angle(linemap.alpha[j] - observed.alpha[b]
                                           - linemap.alpha[i] + observed.alpha[a]))
        ci, si = np.cos(linemap.alpha[i]), np.sin(linemap.alpha[i])
        cj, sj = np.cos(linemap.alpha[j]), np.sin(linemap.alpha[j])
        ri, rj = linemap.rho[i] - observed.rho[a], linemap.rho[j] - observed.rho[b]
        det = ci * sj - si * cj
        x, y = (ri * sj - rj * si) / det, (ci * rj - cj * ri) / det
        poses = np.stack([x, y, th], axis=1)
        ok = np.ones(len(poses), bool)
        for obs_k, m in ((a, i), (b, j)):
            seg = np.stack([observed.start[obs_k], observed.end[obs_k]])
            ok &= _overlaps(linemap, m, _place(seg, poses), p.overlap_tolerance)
        out.append(poses[ok])
    return np.concatenate(out) if out else np.zeros((0, 3))


def distinct_best(poses, scores, keep: int, separation: float, separation_rad: float):
    """The ``keep`` best-scoring poses, each at least ``separation`` apart (greedy NMS)."""
    order = np.argsort(-np.asarray(scores), kind="stable")
    chosen = []
    for k in order:
        q = poses[k]
        if all(math.hypot(q[0] - poses[c][0], q[1] - poses[c][1]) >= separation
               or abs(wrap_angle(q[2] - poses[c][2])) >= separation_rad for c in chosen):
            chosen.append(k)
            if len(chosen) == keep:
                break
    idx = np.array(chosen, np.intp)
    return poses[idx].reshape(-1, 3), np.asarray(scores)[idx]


def relocalize(observed: ObservedLines, points, linemap: LineMap, scorer: MapScorer,
               params: RelocalizeParams | None = None, pairs=None):
    """Best distinct sensor-pose hypotheses for one scan.

    Parameters
    ----------
    observed : ObservedLines
        The scan's lines, sensor frame.
    points : array_like, shape (N, 2)
        The scan's valid points, sensor frame, metres.
    linemap : LineMap
    scorer : MapScorer
        Built from ``linemap``.
    params : RelocalizeParams, optional
    pairs : tuple of ndarray, optional
        :func:`neighbour_pairs` of ``linemap``, computed once by the caller.

    Returns
    -------
    poses : ndarray, shape (k, 3)
        Best first, ``k <= params.keep``.
    scores : ndarray, shape (k,)
        Fraction of ``points`` on a map face at each pose.
    """
    p = params or RelocalizeParams()
    poses = pair_hypotheses(observed, linemap, p, pairs)
    if len(poses) == 0:
        return poses, np.zeros(0)
    pts = np.asarray(points, float).reshape(-1, 2)
    coarse = scorer.score(pts[::4], poses)            # a quarter of the points first
    top = np.argsort(-coarse, kind="stable")[:max(50 * p.keep, 200)]
    poses = poses[top]
    return distinct_best(poses, scorer.score(pts, poses), p.keep, p.separation,
                         math.radians(p.separation_deg))
