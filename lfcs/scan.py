"""Laser scans (a ``sensor_msgs/LaserScan``-like value) and log events.

Pure values; readers that produce them live in ``lfcs_builtins`` / :mod:`lfcs.io`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["LaserScan", "OdometryEvent", "ScanEvent", "LogEvent"]


@dataclass(frozen=True, eq=False)
class LaserScan:
    """One planar laser scan in the sensor frame.

    Attributes
    ----------
    ranges : ndarray, shape (n,)
        Ranges, metres.  ``NaN``, ``inf``, ``0`` (no return) and values
        outside ``[range_min, range_max]`` are invalid (see :meth:`valid`).
    angle_min : float
        Bearing of beam 0, radians.
    angle_increment : float
        Bearing step, radians (may be negative).
    range_min, range_max : float
        Valid range interval, metres.
    stamp : float
        Acquisition time of beam 0, seconds.
    time_increment : float
        Time between beams, seconds (0 when unknown).
    """

    ranges: np.ndarray
    angle_min: float
    angle_increment: float
    range_min: float = 0.0
    range_max: float = np.inf
    stamp: float = 0.0
    time_increment: float = 0.0

    def __post_init__(self):
        r = np.array(self.ranges, dtype=float).reshape(-1)
        r.setflags(write=False)
        object.__setattr__(self, "ranges", r)

    def __len__(self) -> int:
        return int(self.ranges.shape[0])

    @property
    def bearings(self) -> np.ndarray:
        """Beam bearings, radians, shape (n,)."""
        return self.angle_min + self.angle_increment * np.arange(len(self))

    @property
    def angle_max(self) -> float:
        """Bearing of the last beam, radians."""
        return self.angle_min + self.angle_increment * max(len(self) - 1, 0)

    def valid(self) -> np.ndarray:
        """Mask of usable beams: finite, non-zero and in ``[range_min, range_max]``."""
        r = self.ranges
        with np.errstate(invalid="ignore"):
            return np.isfinite(r) & (r > 0) & (r >= self.range_min) & (r <= self.range_max)

    def invalid_count(self) -> int:
        """How many beams :meth:`valid` masks."""
        return int(len(self) - np.count_nonzero(self.valid()))

    def points(self, mask=None) -> np.ndarray:
        """Cartesian points (sensor frame, metres) of the beams in ``mask`` (default valid)."""
        mask = self.valid() if mask is None else mask
        r, b = self.ranges[mask], self.bearings[mask]
        return np.stack([r * np.cos(b), r * np.sin(b)], axis=-1)

    def with_ranges(self, ranges) -> "LaserScan":
        """A copy with other ranges (same geometry and stamp)."""
        return LaserScan(ranges, self.angle_min, self.angle_increment, self.range_min,
                         self.range_max, self.stamp, self.time_increment)


@dataclass(frozen=True)
class OdometryEvent:
    """An odometry pose ``(x, y, theta)`` (odom frame, metres, radians) at ``t`` seconds."""

    t: float
    pose: tuple
    twist: tuple | None = None  # (v m/s, omega rad/s) when the source has it


@dataclass(frozen=True, eq=False)
class ScanEvent:
    """A scan at ``t`` seconds, with the odometry pose the log attached, if any."""

    t: float
    scan: LaserScan
    odom_pose: tuple | None = None
    source_line: int | None = field(default=None, compare=False)


LogEvent = OdometryEvent | ScanEvent
