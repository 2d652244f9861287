"""Laser scans (a ``sensor_msgs/LaserScan``-like value) and log events.

Pure values; readers that produce them live in ``lfcs.plugins.builtins`` / :mod:`lfcs.io`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from lfcs.errors import InputError

__all__ = ["LaserScan", "OdometryEvent", "ScanEvent", "LogEvent", "TimeOrder", "OnBackwards"]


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

#: The policy for an event older than the previous one, as a reader parameter.
OnBackwards = Annotated[Literal["pass", "error", "skip"], Field(
    description="a timestamp going backwards: pass it on (lfcs run then applies "
    "[log] on_time_backwards), error, or skip and count")]


class TimeOrder:
    """Enforces non-decreasing event times while streaming.

    Parameters
    ----------
    path : str or Path
        The log (named in errors).
    on_backwards : {"error", "skip", "pass"}
        Raise :class:`InputError`, drop the event and count it in
        :attr:`skipped`, or pass it on (the consumer decides, e.g. the
        pipeline's ``[log] on_time_backwards``; counted in :attr:`backwards`).
    """

    def __init__(self, path, on_backwards: str = "error"):
        if on_backwards not in ("error", "skip", "pass"):
            raise ValueError("on_backwards must be 'error', 'skip' or 'pass', "
                             f"not {on_backwards!r}")
        self.path, self.policy = path, on_backwards
        self.last = -math.inf
        self.skipped = 0
        self.backwards = 0

    def accept(self, t: float, where: str) -> bool:
        """True when ``t`` keeps the order; ``where`` names the record in errors."""
        if t >= self.last:
            self.last = t
            return True
        self.backwards += 1
        if self.policy == "pass":
            return True
        if self.policy == "skip":
            self.skipped += 1
            return False
        raise InputError(self.path, f"{where}: timestamp {t!r} goes backwards "
                                    f"(previous {self.last!r})")
