"""lfcs-ransac: a RANSAC line extractor for lfcs (a sample third-party plugin).

Registered as the extractor ``ransac`` through the ``lfcs_register_extractors``
hook; lfcs finds this module through the ``lfcs`` entry point
``ransac = "lfcs_ransac"`` of this distribution.

Algorithm (per scan, deterministic for a given ``seed``):

1. valid beams -> points (sensor frame) and their covariances (paper Eq. 12,
   :func:`lfcs.noise.point_covariances`);
2. repeat up to ``max_lines`` times: draw ``iterations`` point pairs from the
   points not yet used, keep the candidate line with most inliers (distance
   below ``threshold``); split its inliers where consecutive ones (sorted
   along the line) are more than ``max_gap`` apart and keep the longest run
   if it has ``min_points`` points and ``min_length`` metres; those points
   are used up;
3. fit every kept run by weighted maximum likelihood with its ``(rho,
   alpha)`` covariance (:func:`lfcs.scans.linefit.fit_lines`, Eqs. 13-18).
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from lfcs.features import ObservedLines
from lfcs.geometry import project_on_line, segment_normals
from lfcs.plugins.hookspecs import hookimpl
from lfcs.noise import PolarNoise, point_covariances

__all__ = ["RansacParams", "RansacExtractor", "lfcs_register_extractors"]
__version__ = "0.1.0"


class RansacParams(BaseModel):
    """Parameters of the ``ransac`` extractor (metres, radians)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    seed: int = Field(0, description="seed of the random generator (drawn anew per scan)")
    iterations: int = Field(150, ge=1, le=100_000, description="candidate lines per line found")
    threshold: float = Field(0.03, gt=0, description="inlier distance, metres")
    min_points: int = Field(6, ge=2, description="points a line needs")
    min_length: float = Field(0.3, ge=0, description="shortest line, metres")
    max_gap: float = Field(0.4, gt=0,
                           description="largest gap between neighbouring inliers, metres")
    max_lines: int = Field(30, ge=1, description="lines per scan at most")
    sigma_range: float = Field(0.026, gt=0, description="range noise std, metres")
    sigma_bearing: float = Field(float(np.deg2rad(0.125)), ge=0,
                                 description="bearing noise std, radians")


def _best_candidate(points, rng, params):
    """Inlier mask of the candidate line with most inliers (None if too few)."""
    m = points.shape[0]
    pairs = rng.integers(0, m, size=(params.iterations, 2))
    a, b = points[pairs[:, 0]], points[pairs[:, 1]]
    with np.errstate(divide="ignore", invalid="ignore"):
        normal = segment_normals(a, b, on_degenerate="nan")
    offset = np.einsum("ij,ij->i", normal, a)
    dist = np.abs(points @ normal.T - offset)  # (m, iterations); NaN for degenerate pairs
    with np.errstate(invalid="ignore"):
        counts = np.count_nonzero(dist < params.threshold, axis=0)
    best = int(np.argmax(counts))
    if counts[best] < params.min_points:
        return None, None
    return dist[:, best] < params.threshold, normal[best]


def _longest_run(points, inliers, normal, params):
    """Indices (into ``points``) of the longest gap-free run of inliers, or None."""
    idx = np.flatnonzero(inliers)
    along = points[idx] @ np.array([-normal[1], normal[0]])
    order = np.argsort(along, kind="stable")
    idx, along = idx[order], along[order]
    breaks = np.flatnonzero(np.diff(along) > params.max_gap) + 1
    runs = np.split(np.arange(idx.size), breaks)
    lengths = np.array([along[r[-1]] - along[r[0]] for r in runs])
    best = int(np.argmax(lengths))
    run = runs[best]
    if run.size < params.min_points or lengths[best] < params.min_length:
        return None
    return idx[run]


def _project(points, rho, alpha):
    u = np.stack([np.cos(alpha), np.sin(alpha)], axis=-1)
    return points - (np.einsum("ij,ij->i", points, u) - rho)[:, None] * u


class RansacExtractor:
    """RANSAC line extractor (``ransac``); see the module docstring."""

    def __init__(self, params: RansacParams):
        self.params = params
        self.noise = PolarNoise(sigma_range=params.sigma_range, sigma_bearing=params.sigma_bearing)

    def _runs(self, points):
        rng = np.random.default_rng(self.params.seed)  # per call: deterministic
        left = np.arange(points.shape[0])
        runs = []
        while len(runs) < self.params.max_lines and left.size >= self.params.min_points:
            inliers, normal = _best_candidate(points[left], rng, self.params)
            if inliers is None:
                break
            run = _longest_run(points[left], inliers, normal, self.params)
            if run is None:
                break
            runs.append(np.sort(left[run]))
            left = np.delete(left, run)
        return sorted(runs, key=lambda r: int(r[0]))

    def extract(self, scan) -> ObservedLines:
        """Lines of ``scan`` (an :class:`lfcs.scans.scan.LaserScan`), sensor frame."""
        from lfcs.scans.linefit import fit_lines

        valid = scan.valid()
        ranges, bearings = scan.ranges[valid], scan.bearings[valid]
        points = scan.points(valid)
        runs = self._runs(points) if points.shape[0] >= self.params.min_points else []
        if not runs:
            return ObservedLines.empty()
        order = np.concatenate(runs)
        offsets = np.concatenate([[0], np.cumsum([r.size for r in runs])])
        covs = point_covariances(ranges[order], bearings[order], self.noise)
        rho, alpha, cov = fit_lines(points[order], covs, offsets)
        counts = np.diff(offsets)
        line_of = np.repeat(np.arange(len(runs)), counts)
        feet = _project(points[order], rho[line_of], alpha[line_of])
        along = project_on_line(feet, rho[line_of], alpha[line_of])
        first = np.array([o + np.argmin(along[o:o + c]) for o, c in zip(offsets[:-1], counts)])
        last = np.array([o + np.argmax(along[o:o + c]) for o, c in zip(offsets[:-1], counts)])
        return ObservedLines(rho, alpha, cov, counts, feet[first], feet[last])


@hookimpl
def lfcs_register_extractors(registry):
    """Register ``ransac`` (the hook lfcs calls with its extractor registry)."""
    registry.register("ransac", RansacExtractor, params=RansacParams,
                      description="RANSAC line extractor (seeded), ML refit with covariances")
