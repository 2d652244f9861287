"""Pure scan filters: range gating, isolated-outlier removal, de-skewing.

Every function takes a :class:`~lfcs.scans.scan.LaserScan` (or its arrays) and
returns a new scan whose rejected beams are ``NaN``; the input is never
modified.  The components at the end (``range-gate``, ``outlier``, ``deskew``, each a
:class:`~lfcs.components.ScanFilter` with its parameter model) are registered
by the built-in plugin :mod:`lfcs.plugins.builtins.scan_filters`.

De-skewing (ego-motion compensation)
------------------------------------
A rotating-mirror laser takes beam ``i`` at ``stamp + i * time_increment``.
While the robot moves with a constant sensor twist ``(v, omega)`` (m/s along
the sensor's x axis, rad/s) the sensor pose at beam time ``t`` relative to
the pose at the reference time is the arc

``theta(t) = omega t``, ``x(t) = v sin(omega t) / omega``,
``y(t) = v (1 - cos(omega t)) / omega``

(``x = v t``, ``y = 0`` when ``omega = 0``).  Each beam's point is moved into
the reference frame, and the scan is resampled on its own bearing grid by
intersecting each grid ray with the chord between the two consecutive moved
points that bracket it -- exact for straight walls.  Chords across a
depth jump (see :func:`deskew`) are not interpolated (the nearer endpoint's
range is used when it lies within half a beam step, else ``NaN``).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from lfcs.models import StrictModel
from lfcs.scans.scan import LaserScan

__all__ = [
    "range_gate",
    "median_outliers",
    "isolated_outliers",
    "sweep_poses",
    "deskew",
    "RangeGateParams", "OutlierParams", "DeskewParams", "RangeGate", "OutlierFilter", "Deskew",
]


def _with_rejected(scan: LaserScan, rejected: np.ndarray) -> LaserScan:
    ranges = np.where(rejected, np.nan, scan.ranges)
    return scan.with_ranges(ranges)


def _usable(scan: LaserScan, min_range: float = 0.0, max_range: float = np.inf) -> np.ndarray:
    """``scan.valid()`` intersected with ``[min_range, max_range]`` (NaN compares False)."""
    r = scan.ranges
    return scan.valid() & (r >= min_range) & (r <= max_range)


def range_gate(scan: LaserScan, min_range: float = 0.0, max_range: float = np.inf) -> LaserScan:
    """Reject beams that are invalid or outside ``[min_range, max_range]``.

    Parameters
    ----------
    scan : LaserScan
    min_range, max_range : float
        Gate in metres, intersected with the scan's own
        ``[range_min, range_max]``.

    Returns
    -------
    LaserScan
        A copy with rejected beams (also zero, NaN and inf ranges) set to NaN.
    """
    keep = _usable(scan, min_range, max_range)
    return scan.with_ranges(np.where(keep, scan.ranges, np.nan))


def _padded_windows(values: np.ndarray, half_width: int, fill) -> np.ndarray:
    """Rows ``values[i - half_width : i + half_width + 1]`` (``fill`` past the ends)."""
    edge = np.full(half_width, fill, dtype=values.dtype)
    padded = np.concatenate([edge, values, edge])
    return padded[np.arange(values.size)[:, None] + np.arange(2 * half_width + 1)]


def median_outliers(scan: LaserScan, half_width: int = 2, max_deviation: float = 0.3,
                    relative: float = 0.05) -> LaserScan:
    """Reject beams far from the median range of their neighbourhood.

    Parameters
    ----------
    scan : LaserScan
    half_width : int
        The window is ``2 * half_width + 1`` beams (invalid beams ignored).
    max_deviation : float
        Allowed ``|r - median|``, metres ...
    relative : float
        ... plus this fraction of the median range.

    Returns
    -------
    LaserScan
        A copy with outliers and invalid beams set to NaN.  A beam whose
        window holds no other valid beam is kept when valid (no evidence).
    """
    valid = _usable(scan)
    hw = int(half_width)
    r = np.where(valid, scan.ranges, np.inf)  # invalid beams sort last in each window
    windows = np.sort(_padded_windows(r, hw, np.inf), axis=1)
    count = _padded_windows(valid, hw, False).sum(axis=1)
    rows = np.arange(r.size)
    count = np.maximum(count, 1)
    median = 0.5 * (windows[rows, (count - 1) // 2] + windows[rows, count // 2])
    outlier = np.abs(scan.ranges - median) > max_deviation + relative * median
    return scan.with_ranges(np.where(valid & ~outlier, scan.ranges, np.nan))


def isolated_outliers(scan: LaserScan, max_distance: float = 0.1, spacing_factor: float = 3.0,
                      half_width: int = 1, min_neighbours: int = 1) -> LaserScan:
    """Reject points with too few close neighbours among the adjacent beams.

    A neighbour ``j`` (``0 < |i - j| <= half_width``) is close when the
    Euclidean distance between the points is at most
    ``max_distance + spacing_factor * r_i * |angle_increment| * |i - j|``
    metres (the second term follows the beam spacing at range ``r_i``).

    Parameters
    ----------
    scan : LaserScan
    max_distance : float
        Metres.
    spacing_factor : float
        Multiple of the beam spacing allowed on top of ``max_distance``.
    half_width : int
        Beams on each side that count as neighbours.
    min_neighbours : int
        Close neighbours a point needs to be kept.

    Returns
    -------
    LaserScan
        A copy with isolated and invalid beams set to NaN.
    """
    valid = _usable(scan)
    r = np.where(valid, scan.ranges, np.nan)
    b = scan.bearings
    x, y = r * np.cos(b), r * np.sin(b)
    close = np.zeros(len(scan), dtype=np.int64)
    step = abs(scan.angle_increment)
    for k in range(1, int(half_width) + 1):
        d = np.hypot(x[k:] - x[:-k], y[k:] - y[:-k])
        ok_fwd = d <= max_distance + spacing_factor * r[:-k] * step * k
        ok_bwd = d <= max_distance + spacing_factor * r[k:] * step * k
        close[:-k] += ok_fwd
        close[k:] += ok_bwd
    return _with_rejected(scan, ~valid | (close < min_neighbours))


def sweep_poses(times, v: float, omega: float) -> np.ndarray:
    """Sensor poses along a constant-twist arc, relative to ``t = 0``.

    Parameters
    ----------
    times : array_like, shape (n,)
        Seconds from the reference time.
    v, omega : float
        Forward speed (m/s) and turn rate (rad/s) of the sensor.

    Returns
    -------
    ndarray, shape (n, 3)
        ``(x, y, theta)`` in metres and radians (theta not wrapped).
    """
    t = np.asarray(times, float)
    theta = omega * t
    if abs(omega) < 1e-12:
        return np.stack([v * t, np.zeros_like(t), theta], axis=-1)
    return np.stack([v * np.sin(theta) / omega, v * (1.0 - np.cos(theta)) / omega, theta], -1)


def _moved_points(scan: LaserScan, bearings, v: float, omega: float, reference: float):
    """Indices of the valid beams, their points in the reference frame and the
    points' bearings (unwrapped, continuous with the beams' own)."""
    idx = np.flatnonzero(_usable(scan))
    pose = sweep_poses(scan.time_increment * idx - reference, v, omega)
    r = scan.ranges[idx]
    heading = bearings[idx] + pose[:, 2]
    c, s = np.cos(heading), np.sin(heading)
    px, py = pose[:, 0] + r * c, pose[:, 1] + r * s
    along = r + pose[:, 0] * c + pose[:, 1] * s
    across = pose[:, 1] * c - pose[:, 0] * s
    return idx, px, py, heading + np.arctan2(across, along)


def _resample(scan: LaserScan, bearings, idx, x, y, bearing, max_gap: float,
              gap_ratio: float) -> np.ndarray:
    """Ranges on the scan's bearing grid from moved points (see module doc)."""
    sign = 1.0 if scan.angle_increment >= 0 else -1.0
    grid = sign * bearings
    out = np.full(len(scan), np.nan)
    if idx.size == 0:
        return out
    key = sign * bearing
    keys = np.maximum.accumulate(key)  # searchsorted needs a sorted array
    a = np.clip(np.searchsorted(keys, grid, side="right") - 1, 0, max(idx.size - 2, 0))
    b = np.minimum(a + 1, idx.size - 1)
    dist = np.hypot(x, y)
    ra, rb = dist[a], dist[b]
    ux, uy = np.cos(bearings), np.sin(bearings)
    xa, ya, dx, dy = x[a], y[a], x[b] - x[a], y[b] - y[a]
    den = ux * dy - uy * dx
    s = np.divide(uy * xa - ux * ya, den, out=np.full(den.shape, np.nan), where=den != 0)
    chord = ux * (xa + s * dx) + uy * (ya + s * dy)
    ka, kb = key[a], key[b]
    continuous = np.abs(ra - rb) <= max_gap + gap_ratio * np.minimum(ra, rb)
    pair = (idx[b] - idx[a] == 1) & (kb > ka) & continuous
    smooth = pair & (s >= -1e-9) & (s <= 1 + 1e-9) & (ka <= grid) & (grid <= kb)
    gap_a, gap_b = np.abs(ka - grid), np.abs(kb - grid)
    close = np.minimum(gap_a, gap_b) <= 0.5 * abs(scan.angle_increment)
    out[close] = np.where(gap_a <= gap_b, ra, rb)[close]
    out[smooth] = chord[smooth]
    out[~(out > 0)] = np.nan
    return out


def deskew(scan: LaserScan, v: float, omega: float, *, reference: str = "first",
           max_gap: float = 0.3, gap_ratio: float = 0.25) -> LaserScan:
    """Compensate the sensor's motion during the sweep (see module doc).

    Parameters
    ----------
    scan : LaserScan
        ``time_increment`` must be known (a scan with 0 is returned as is).
    v, omega : float
        Sensor forward speed (m/s) and turn rate (rad/s) during the sweep.
    reference : {"first", "middle", "last"}
        Beam whose acquisition pose the output is expressed in; ``"first"``
        is the scan's ``stamp``.  The output's ``stamp`` is that beam's time.
    max_gap, gap_ratio : float
        Two consecutive beams whose ranges differ by more than
        ``max_gap + gap_ratio * min(r_a, r_b)`` metres are a depth jump: no
        chord is interpolated across it.

    Returns
    -------
    LaserScan
        Same bearing grid, invalid beams NaN, ``time_increment`` 0 (an
        instantaneous scan); without motion or ``time_increment`` only the
        invalid beams are set to NaN.
    """
    if scan.time_increment == 0.0 or (v == 0.0 and omega == 0.0) or len(scan) < 2:
        return range_gate(scan)
    index = {"first": 0.0, "middle": 0.5 * (len(scan) - 1), "last": float(len(scan) - 1)}
    if reference not in index:
        raise ValueError(f"reference must be first, middle or last, not {reference!r}")
    ref_time = index[reference] * scan.time_increment
    bearings = scan.bearings
    moved = _moved_points(scan, bearings, float(v), float(omega), ref_time)
    ranges = _resample(scan, bearings, *moved, max_gap, gap_ratio)
    return LaserScan(ranges, scan.angle_min, scan.angle_increment, scan.range_min,
                     scan.range_max, scan.stamp + ref_time, 0.0)


# ------------------------------------------------------------------ components
class RangeGateParams(StrictModel):
    """Parameters of ``range-gate``."""

    min_range: float = Field(0.0, ge=0, description="shortest kept range, metres")
    max_range: float | None = Field(None, gt=0, description="longest kept range, metres "
                                    "(default: the scan's range_max)")

    @model_validator(mode="after")
    def _ordered(self):
        if self.max_range is not None and self.max_range <= self.min_range:
            raise ValueError("max_range must be greater than min_range")
        return self


class OutlierParams(StrictModel):
    """Parameters of ``outlier`` (isolated-point removal)."""

    method: Literal["neighbour", "median"] = Field(
        "neighbour", description="neighbour: too few close adjacent points; "
        "median: too far from the window's median range")
    half_width: int = Field(1, ge=1, le=50, description="beams on each side considered")
    max_distance: float = Field(0.1, gt=0, description="neighbour: allowed point distance, "
                                "metres, on top of spacing_factor beam spacings")
    spacing_factor: float = Field(3.0, ge=0, description="neighbour: beam spacings allowed")
    min_neighbours: int = Field(1, ge=1, description="neighbour: close neighbours required")
    max_deviation: float = Field(0.3, gt=0, description="median: allowed |r - median|, metres")
    relative: float = Field(0.05, ge=0, description="median: plus this fraction of the median")


class DeskewParams(StrictModel):
    """Parameters of ``deskew`` (ego-motion compensation)."""

    reference: Literal["first", "middle", "last"] = Field(
        "first", description="beam whose pose the de-skewed scan is expressed in")
    max_gap: float = Field(0.3, ge=0, description="depth jump not interpolated, metres ...")
    gap_ratio: float = Field(0.25, ge=0, description="... plus this fraction of the range")


class RangeGate:
    """Rejects beams outside ``[min_range, max_range]`` (and invalid ones)."""

    def __init__(self, params: RangeGateParams):
        self.params = params

    def apply(self, scan, motion=None):
        hi = math.inf if self.params.max_range is None else self.params.max_range
        return range_gate(scan, self.params.min_range, hi)


class OutlierFilter:
    """Rejects isolated points (neighbour distance or median test)."""

    def __init__(self, params: OutlierParams):
        self.params = params

    def apply(self, scan, motion=None):
        p = self.params
        if p.method == "median":
            return median_outliers(scan, p.half_width, p.max_deviation, p.relative)
        return isolated_outliers(scan, p.max_distance, p.spacing_factor, p.half_width,
                                 p.min_neighbours)


class Deskew:
    """De-skews a scan with the sensor's ``(v, omega)`` during the sweep.

    Without ``motion`` or without ``time_increment`` only invalid beams are
    set to NaN.
    """

    def __init__(self, params: DeskewParams):
        self.params = params

    def apply(self, scan, motion=None):
        v, omega = (0.0, 0.0) if motion is None else (float(m) for m in motion)
        return deskew(scan, v, omega, reference=self.params.reference,
                      max_gap=self.params.max_gap, gap_ratio=self.params.gap_ratio)
