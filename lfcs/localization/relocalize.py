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
few distinct ones kept.  :mod:`lfcs.localization.recovery` confirms them
over several scans.

Pure numerics: arrays and maps in, arrays out.  Units metres and radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from lfcs.features import ObservedLines
from lfcs.geometry import project_on_line, segment_lengths, wrap_angle
from lfcs.grid import OCCUPIED, rasterize
from lfcs.linemap import LineMap

__all__ = ["RelocalizeParams", "MapScorer", "pair_hypotheses", "distinct_best", "relocalize"]


class RelocalizeParams(BaseModel):
    """Parameters of global re-localization (``[recovery.relocalize]``)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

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


@dataclass(frozen=True)
class MapScorer:
    """Which cells of the plane lie within ``hit_distance`` of a map face.

    Attributes
    ----------
    hit : ndarray of bool, shape (H, W)
        Row 0 is the bottom row (as :class:`lfcs.grid.OccupancyGrid`).
    origin : tuple of float
        Lower-left corner, metres.
    resolution : float
        Cell side, metres.
    """

    hit: np.ndarray
    origin: tuple
    resolution: float

    @classmethod
    def build(cls, linemap: LineMap, resolution: float = 0.05,
              hit_distance: float = 0.1) -> "MapScorer":
        """Rasterize ``linemap`` and dilate the faces by ``hit_distance``."""
        grid = rasterize(linemap, resolution=resolution, margin=1.0 + hit_distance)
        occ = grid.data == OCCUPIED
        r = int(math.ceil(hit_distance / resolution))
        hit = occ.copy()
        for dy in range(-r, r + 1):
            for dx in range(-r, r + 1):
                if dx * dx + dy * dy <= r * r and (dx or dy):
                    hit |= np.roll(np.roll(occ, dy, 0), dx, 1)
        return cls(hit, grid.origin, grid.resolution)

    def score(self, points, poses, chunk: int = 4096) -> np.ndarray:
        """Fraction of ``points`` (N, 2, sensor frame) hitting a face, per pose (H, 3)."""
        pts = np.asarray(points, float).reshape(-1, 2)
        poses = np.asarray(poses, float).reshape(-1, 3)
        out = np.zeros(len(poses))
        if len(pts) == 0:
            return out
        rows, cols = self.hit.shape
        for lo in range(0, len(poses), chunk):
            p = poses[lo:lo + chunk]
            c, s = np.cos(p[:, 2:3]), np.sin(p[:, 2:3])
            gx = p[:, 0:1] + c * pts[:, 0] - s * pts[:, 1]
            gy = p[:, 1:2] + s * pts[:, 0] + c * pts[:, 1]
            ci = np.floor((gx - self.origin[0]) / self.resolution).astype(np.intp)
            ri = np.floor((gy - self.origin[1]) / self.resolution).astype(np.intp)
            inside = (ci >= 0) & (ci < cols) & (ri >= 0) & (ri < rows)
            val = self.hit[np.clip(ri, 0, rows - 1), np.clip(ci, 0, cols - 1)] & inside
            out[lo:lo + chunk] = val.mean(axis=1)
        return out


def _observed_pairs(observed: ObservedLines, params: RelocalizeParams):
    """Index pairs ``(a, b)`` of long, non-parallel observed lines, longest first."""
    lengths = observed.lengths
    idx = np.flatnonzero(lengths >= params.min_line_length)
    idx = idx[np.argsort(-lengths[idx], kind="stable")][:params.max_observed_lines]
    min_sin = math.sin(math.radians(params.min_pair_angle_deg))
    pairs = [(a, b) for n, a in enumerate(idx) for b in idx[n + 1:]
             if abs(math.sin(observed.alpha[a] - observed.alpha[b])) >= min_sin]
    return pairs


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
                    params: RelocalizeParams | None = None) -> np.ndarray:
    """Sensor poses placing two observed lines on two map lines.

    Parameters
    ----------
    observed : ObservedLines
        Sensor frame.
    linemap : LineMap
        Map frame.
    params : RelocalizeParams, optional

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
    out = []
    for a, b in _observed_pairs(observed, p):
        ia = np.flatnonzero(m_len >= 0.5 * observed.lengths[a])
        ib = np.flatnonzero(m_len >= 0.5 * observed.lengths[b])
        d_obs = wrap_angle(observed.alpha[a] - observed.alpha[b])
        dm = wrap_angle(linemap.alpha[ia][:, None] - linemap.alpha[ib][None, :] - d_obs)
        i, j = np.nonzero(np.abs(dm) <= tol)
        i, j = ia[i], ib[j]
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
               params: RelocalizeParams | None = None):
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

    Returns
    -------
    poses : ndarray, shape (k, 3)
        Best first, ``k <= params.keep``.
    scores : ndarray, shape (k,)
        Fraction of ``points`` on a map face at each pose.
    """
    p = params or RelocalizeParams()
    poses = pair_hypotheses(observed, linemap, p)
    if len(poses) == 0:
        return poses, np.zeros(0)
    pts = np.asarray(points, float).reshape(-1, 2)
    coarse = scorer.score(pts[::4], poses)            # a quarter of the points first
    top = np.argsort(-coarse, kind="stable")[:max(50 * p.keep, 200)]
    poses = poses[top]
    return distinct_best(poses, scorer.score(pts, poses), p.keep, p.separation,
                         math.radians(p.separation_deg))
