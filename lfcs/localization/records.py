"""What a localization run produces and keeps: one :class:`Estimate` per scan, the
:class:`RunStats` counters, and the odometry bookkeeping of the per-scan loop."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from lfcs.geometry import angle_diff

__all__ = ["Estimate", "ScanDetail", "RunStats", "scan_detail", "TRACKING", "UNCONFIRMED", "LOST",
           "STATUSES"]

_NO_PAIRS = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, bool))
#: The status of a scan's estimate (the trajectory CSV's ``status`` column):
#: ``tracking`` -- the filter tracks the robot; ``unconfirmed`` -- ``lfcs run --global``
#: before a pose is confirmed (the pose is the odometry's guess, no localization yet);
#: ``lost`` -- the monitor lost the track after it had been tracked (recovering).
TRACKING, UNCONFIRMED, LOST = "tracking", "unconfirmed", "lost"
STATUSES = (TRACKING, UNCONFIRMED, LOST)


class ScanDetail(NamedTuple):
    """What the filter saw and did in one scan (kept only when asked: ``lfcs run --mcap``).

    Attributes
    ----------
    scan : LaserScan
        The scan after the scan filters (what the extractor saw), sensor frame.
    observed : ObservedLines
        The lines extracted from it, sensor frame.
    observed_index, map_index : ndarray of int, shape (M,)
        The matched pairs: observed line ``observed_index[i]`` with map line
        ``map_index[i]``.
    accepted : ndarray of bool, shape (M,)
        Which pairs the gate accepted (those that corrected the pose).
    odometry : tuple of float or None
        The odometry pose ``(x, y, theta)`` (odometry frame, metres and
        radians) the estimate was propagated to, ``None`` before any.
    """

    scan: object
    observed: object
    observed_index: np.ndarray
    map_index: np.ndarray
    accepted: np.ndarray
    odometry: tuple | None

    def coverage(self) -> float:
        """Fraction of the scan's valid beams on the lines that corrected the pose (0..1)."""
        valid = int(np.count_nonzero(self.scan.valid())) if len(self.scan) else 0
        if valid == 0:
            return 0.0
        used = np.unique(np.asarray(self.observed_index)[np.asarray(self.accepted, bool)])
        return min(1.0, float(np.asarray(self.observed.n_points)[used].sum()) / valid)


def scan_detail(scan, observed, pairs, odom) -> ScanDetail:
    """A :class:`ScanDetail`; ``pairs`` ``(observed index, map index, accepted)`` or ``None``."""
    if pairs is None:
        pairs = _NO_PAIRS
    if odom is not None and type(odom) is not tuple:
        odom = tuple(float(v) for v in odom)
    return ScanDetail(scan, observed, pairs[0], pairs[1], pairs[2], odom)


class Estimate(NamedTuple):
    """The filter's state after one scan.

    Attributes
    ----------
    t : float
        Scan time, seconds.
    x, y, theta : float
        Robot pose in the map, metres and radians.
    cov : ndarray, shape (3, 3)
        Pose covariance.
    n_extracted : int
        Lines extracted from the scan.
    n_matched : int
        Lines associated with a map line by the matcher.
    nis : float
        Normalized innovation squared of the matched lines (``2 n_matched`` dof).
    lost : bool
        The track is not trusted (lost, or not confirmed yet): ``status != "tracking"``.
    n_used : int
        Matched lines the gate accepted (those that corrected the pose).
    detail : ScanDetail or None
        The scan, its lines and matches (only when the pipeline keeps them).
    confirmed : bool
        False while ``lfcs run --global`` has not confirmed a pose yet (the pose is
        then the odometry's guess).
    """

    t: float
    x: float
    y: float
    theta: float
    cov: np.ndarray
    n_extracted: int
    n_matched: int
    nis: float
    lost: bool
    n_used: int = 0
    detail: ScanDetail | None = None
    confirmed: bool = True

    @property
    def status(self) -> str:
        """One of :data:`STATUSES`: ``unconfirmed`` (not confirmed yet), ``lost`` (flagged
        lost after a confirmed or given start) or ``tracking``."""
        return UNCONFIRMED if not self.confirmed else LOST if self.lost else TRACKING


@dataclass
class RunStats:
    """Counters of a run (what was read, skipped and matched)."""

    scans: int = 0
    odometry: int = 0
    skipped_backwards: int = 0
    skipped_no_pose: int = 0
    nan_beams: int = 0
    extracted: int = 0
    matched: int = 0
    gate_rejected: int = 0
    lost_scans: int = 0
    #: scans whose nominal prediction the motion model's gross-error component replaced
    realigned: int = 0
    #: off-the-map scans whose step the previous scan's lines measured (scan_step)
    scan_steps: int = 0
    #: ``(kind, detail)`` of every recovery transition ("lost", "recovered", "relocalized")
    recovery_events: list = field(default_factory=list)

    @property
    def mean_matched(self) -> float:
        """Mean matched lines per processed scan."""
        done = self.scans - self.skipped_no_pose
        return self.matched / done if done > 0 else 0.0


@dataclass
class OdometryTrack:
    """The odometry a run has seen: the latest message, the one before, and the pose
    (and scan time) the estimate was last propagated to."""

    last: tuple | None = None
    last_t: float | None = None
    prev: tuple | None = None       # (t, pose) of the message before the latest
    ref: tuple | None = None
    ref_t: float | None = None

    def observe(self, t: float, pose) -> None:
        if self.last is not None and t > self.last_t:
            self.prev = (self.last_t, self.last)
        self.last, self.last_t = pose, t

    def velocity(self):
        """``(v, omega)`` between the last two messages, or ``None``."""
        return None if self.prev is None else velocity_between(self.prev, self.last_t, self.last)


def velocity_between(prev, t, pose):
    """``(v, omega)`` (m/s, rad/s) between the previous odometry message and this one."""
    t0, p0 = prev
    dt = t - t0
    c, s = math.cos(p0[2]), math.sin(p0[2])
    v = ((pose[0] - p0[0]) * c + (pose[1] - p0[1]) * s) / dt      # signed: reversing < 0
    dth = angle_diff(pose[2], p0[2])
    return (v, dth / dt)
