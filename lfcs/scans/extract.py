"""Split-and-merge line extraction (§4.2) with ML line covariances (§5).

:func:`extract_lines` turns a :class:`~lfcs.scans.scan.LaserScan` into
:class:`~lfcs.features.ObservedLines`: preprocessing (range gating,
isolated-outlier removal), segmentation into continuous runs with a
range-adaptive gap, iterative split at the point farthest from the chord,
minimum points, chi-square merge of adjacent collinear lines (also across the
start/end seam of a 360 deg scan), final weighted ML fit with the
covariance of Eqs. 12-18, and a minimum length.  The inner loops run in the
compiled kernel of :mod:`lfcs.kernels.segmentation` (imported, with numba, on
first use).

Example
-------
>>> params = SplitMergeParams(split_distance=0.05)
>>> lines = extract_lines(scan, params)          # doctest: +SKIP
>>> lines.rho, lines.alpha, lines.covariance     # doctest: +SKIP
"""

from __future__ import annotations

import functools
import math

import numpy as np
from pydantic import ConfigDict, Field, model_validator

from lfcs.features import ObservedLines
from lfcs.gating import chi2_quantile
from lfcs.models import StrictModel
from lfcs.noise import PolarNoise
from lfcs.scans.scan import LaserScan

__all__ = ["SplitMergeParams", "SplitMergeExtractor", "extract_lines", "is_full_circle"]


class SplitMergeParams(StrictModel):
    """Parameters of the split-and-merge extractor (metres, degrees where named).

    Attributes
    ----------
    range_min, range_max : float
        Range gate, metres (intersected with the scan's own interval).
    remove_isolated : bool
        Drop points farther than the gap from both neighbours.
    gap_distance : float
        Constant part of the break distance between consecutive points, metres.
    gap_incidence_deg : float
        Smallest incidence angle ``lambda`` still joined: the break distance
        grows by ``r * |dphi| / sin(lambda)`` per beam (Borges & Aldon).
    split_distance : float
        Split a run while a point lies farther than this from the chord, metres...
    split_sigmas : float
        ...and farther than this many standard deviations of its own noise
        across the chord (Eq. 12), so noise alone rarely splits a wall.
    min_points : int
        Fewest points of a line.
    min_length : float
        Shortest line (extreme points projected on it), metres.
    merge_probability : float
        Adjacent lines merge when their ``(rho, alpha)`` difference passes the
        chi-square gate of this probability (2 dof).
    fit_iterations : int
        ML scoring steps of each line fit.
    noise : PolarNoise
        Per-beam range/bearing noise (Eq. 12).
    """

    model_config = ConfigDict(frozen=True)

    range_min: float = Field(0.02, ge=0, description="range gate minimum, metres")
    range_max: float = Field(40.0, gt=0, description="range gate maximum, metres")
    remove_isolated: bool = Field(True, description="drop points cut off from both neighbours")
    gap_distance: float = Field(0.10, gt=0, description="constant break distance, metres")
    gap_incidence_deg: float = Field(10.0, gt=0, lt=90,
                                     description="smallest joined incidence angle, degrees")
    split_distance: float = Field(0.06, gt=0, description="split threshold, metres")
    split_sigmas: float = Field(4.0, ge=0, description="split only beyond this many standard "
                                "deviations of the farthest point across the chord")
    min_points: int = Field(6, ge=3, description="fewest points per line")
    min_length: float = Field(0.25, ge=0, description="shortest line, metres")
    merge_probability: float = Field(0.99, gt=0, lt=1,
                                     description="chi-square merge gate probability (2 dof)")
    fit_iterations: int = Field(2, ge=1, le=20, description="ML scoring steps per fit")
    noise: PolarNoise = Field(default_factory=PolarNoise)

    @model_validator(mode="after")
    def _ordered(self):
        if self.range_min >= self.range_max:
            raise ValueError(f"range_min {self.range_min} must be below range_max {self.range_max}")
        return self


def is_full_circle(n_beams: int, angle_increment: float) -> bool:
    """Whether ``n_beams`` beams ``angle_increment`` apart cover 360 degrees."""
    step = abs(float(angle_increment))
    return n_beams > 2 and step * n_beams >= 2.0 * math.pi - 0.5 * step


#: Kernel output columns of ``[[R_rr, R_ra], [R_ra, R_aa]]`` (reshaped by ObservedLines).
_COV_COLUMNS = np.array([2, 3, 3, 4])


@functools.cache
def _segmentation():
    """The kernel module :mod:`lfcs.kernels.segmentation`, imported (with numba) on first use."""
    from lfcs.kernels import segmentation

    return segmentation


@functools.lru_cache(maxsize=32)
def _beam_trig(n: int, angle_min: float, angle_increment: float):
    bearings = angle_min + angle_increment * np.arange(n)
    cos_t, sin_t = np.cos(bearings), np.sin(bearings)
    cos_t.setflags(write=False)
    sin_t.setflags(write=False)
    return cos_t, sin_t


@functools.lru_cache(maxsize=64)
def _kernel_params(params: SplitMergeParams, n: int, angle_increment: float,
                   range_min: float, range_max: float) -> np.ndarray:
    step = abs(angle_increment)
    values = {
        "lo": max(params.range_min, range_min, 1e-9),
        "hi": min(params.range_max, range_max),
        "gap": params.gap_distance,
        "gap_slope": step / math.sin(math.radians(params.gap_incidence_deg)),
        "remove_isolated": float(params.remove_isolated),
        "full_circle": float(is_full_circle(n, angle_increment)),
        "split": params.split_distance,
        "min_points": float(params.min_points),
        "min_length": params.min_length,
        "merge_gate": chi2_quantile(params.merge_probability, 2),
        "sigma_range": params.noise.sigma_range,
        "sigma_bearing": params.noise.sigma_bearing,
        "iterations": float(params.fit_iterations),
        "split_sigmas": params.split_sigmas,
    }
    out = np.array([values[k] for k in _segmentation().PARAM_FIELDS], dtype=np.float64)
    out.setflags(write=False)
    return out


def extract_lines(scan: LaserScan, params: SplitMergeParams | None = None) -> ObservedLines:
    """Lines of one scan, sensor frame, with ``(rho, alpha)`` covariances.

    Parameters
    ----------
    scan : LaserScan
        Invalid beams (NaN, inf, 0, outside the range gate) are ignored.
    params : SplitMergeParams, optional
        Defaults to ``SplitMergeParams()``.

    Returns
    -------
    ObservedLines
        In scan order; ``start``/``end`` are the first and last supporting
        points projected on the line.
    """
    params = SplitMergeParams() if params is None else params
    n = len(scan)
    if n < 2:
        return ObservedLines.empty()
    cos_t, sin_t = _beam_trig(n, float(scan.angle_min), float(scan.angle_increment))
    kp = _kernel_params(params, n, float(scan.angle_increment), float(scan.range_min),
                        float(scan.range_max))
    out = _segmentation().extract_kernel(scan.ranges, cos_t, sin_t, kp)
    return ObservedLines(out[:, 0], out[:, 1], out[:, _COV_COLUMNS], out[:, 5], out[:, 6:8],
                         out[:, 8:10])

class SplitMergeExtractor:
    """The ``split-and-merge`` :class:`~lfcs.components.LineExtractor`."""

    def __init__(self, params: SplitMergeParams | None = None):
        self.params = SplitMergeParams() if params is None else params

    def extract(self, scan: LaserScan) -> ObservedLines:
        """See :func:`extract_lines`."""
        return extract_lines(scan, self.params)
