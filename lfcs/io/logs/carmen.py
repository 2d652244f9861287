"""Streaming reader of CARMEN laser logs (``.clf``/``.log``, plain or gzipped).

Messages (metres, radians, seconds)::

    FLASER n r_1 .. r_n x y theta odom_x odom_y odom_theta ipc_timestamp host logger_timestamp
    ROBOTLASER1 laser_type start_angle fov resolution max_range accuracy remission_mode
                n r_1 .. r_n n_rem rem_1 .. rem_nrem laser_x laser_y laser_theta
                robot_x robot_y robot_theta tv rv forward_safety side_safety turn_axis
                ipc_timestamp host logger_timestamp
    ODOM x y theta tv rv accel ipc_timestamp host logger_timestamp

A FLASER's ``n`` beams span ``[-fov/2, +fov/2]`` inclusive (``fov`` = pi
unless given).  Events are yielded in file order with ``t`` = the IPC
timestamp: :class:`~lfcs.scans.scan.OdometryEvent` (``twist = (tv, rv)``) and
:class:`~lfcs.scans.scan.ScanEvent` whose ``odom_pose`` is the message's odometry
pose (FLASER ``odom_*``, ROBOTLASER1 ``robot_*``).  Lines starting ``#``,
``PARAM``, ``NEFF``, ``SYNC`` and other message types carry no event and are
counted in :attr:`CarmenReader.counts`.

Errors: a missing or unreadable file, a truncated or corrupt gzip stream, a
byte that is not UTF-8 text (:mod:`lfcs.io.files.textfile`), a malformed
message (too few fields, a non-number, a NaN range) raise
:class:`~lfcs.errors.InputError` ``(path, "line N: ...")`` -- nothing is
skipped silently.  Infinite ranges are kept (they are invalid beams of the
scan).  Only one line is held in memory at a time.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path
from typing import Iterator

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from lfcs.errors import InputError
from lfcs.io.files.textfile import is_number, open_text
from lfcs.scans.scan import LaserScan, LogEvent, OdometryEvent, ScanEvent

__all__ = ["CarmenParams", "CarmenReader", "iter_carmen"]

_SILENT = ("PARAM", "NEFF", "SYNC")




def _floats(fields, what: str, line_no: int, path) -> np.ndarray:
    try:
        values = np.array(fields, dtype=float)
    except ValueError:
        bad = next(f for f in fields if not is_number(f))
        raise InputError(path, f"line {line_no}: {what}: {bad!r} is not a number") from None
    return values




class CarmenParams(BaseModel):
    """Parameters of the ``carmen`` log reader."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    fov_deg: float | None = Field(
        None, gt=0, le=360,
        description="FLASER field of view, degrees (n beams span [-fov/2, +fov/2]); default 180")


class CarmenReader:
    """The ``carmen`` :class:`~lfcs.components.LogReader`.

    Parameters
    ----------
    fov : float, optional
        FLASER field of view, radians (default pi).

    Attributes
    ----------
    counts : collections.Counter
        Lines by message type of the last :meth:`read` (``"FLASER"``,
        ``"ODOM"``, ``"ROBOTLASER1"``, ``"comment"``, ``"blank"``, other
        types by name), updated while streaming.
    """

    def __init__(self, fov: float | None = None):
        if fov is not None and not (0 < fov <= 2 * math.pi + 1e-9):
            raise ValueError(f"field of view must be in (0, 2 pi] radians, not {fov}")
        self.fov = math.pi if fov is None else float(fov)
        self.counts: Counter = Counter()

    @classmethod
    def from_params(cls, params: CarmenParams) -> "CarmenReader":
        """The reader for validated :class:`CarmenParams` (the registered factory)."""
        return cls(None if params.fov_deg is None else math.radians(params.fov_deg))

    def read(self, path) -> Iterator[LogEvent]:
        """Stream the events of ``path``; see the module docstring."""
        path = Path(path)
        self.counts = Counter()
        with open_text(path) as lines:
            for line_no, line in enumerate(lines, start=1):
                event = self._parse(line, line_no, path)
                if event is not None:
                    yield event

    def _parse(self, line: str, line_no: int, path):
        fields = line.split()
        if not fields:
            self.counts["blank"] += 1
            return None
        kind = fields[0]
        if kind.startswith("#"):
            self.counts["comment"] += 1
            return None
        self.counts[kind] += 1
        if kind == "FLASER":
            return self._flaser(fields, line_no, path)
        if kind == "ODOM":
            return self._odom(fields, line_no, path)
        if kind == "ROBOTLASER1":
            return self._robotlaser(fields, line_no, path)
        return None

    @staticmethod
    def _count(fields, index: int, line_no: int, path, what: str) -> int:
        try:
            n = int(fields[index])
        except (IndexError, ValueError):
            got = fields[index] if index < len(fields) else "end of line"
            raise InputError(path, f"line {line_no}: {fields[0]}: bad {what} {got!r}") from None
        if n < 0:
            raise InputError(path, f"line {line_no}: {fields[0]}: negative {what} {n}")
        return n

    @staticmethod
    def _need(fields, count: int, line_no: int, path) -> None:
        if len(fields) < count:
            raise InputError(path, f"line {line_no}: {fields[0]} truncated: expected "
                                   f"{count} fields, got {len(fields)}")

    @staticmethod
    def _ranges(fields, line_no: int, path) -> np.ndarray:
        ranges = _floats(fields, "range", line_no, path)
        nan = np.flatnonzero(np.isnan(ranges))
        if nan.size:
            raise InputError(path, f"line {line_no}: range {int(nan[0]) + 1} is NaN "
                                   f"({nan.size} NaN range(s))")
        return ranges

    def _flaser(self, fields, line_no: int, path) -> ScanEvent:
        n = self._count(fields, 1, line_no, path, "beam count")
        self._need(fields, n + 11, line_no, path)
        ranges = self._ranges(fields[2:2 + n], line_no, path)
        tail = _floats(fields[2 + n:2 + n + 7], "pose/timestamp", line_no, path)
        step = self.fov / (n - 1) if n > 1 else 0.0
        scan = LaserScan(ranges, -0.5 * self.fov, step, stamp=float(tail[6]))
        return ScanEvent(float(tail[6]), scan, tuple(float(v) for v in tail[3:6]), line_no)

    def _odom(self, fields, line_no: int, path) -> OdometryEvent:
        self._need(fields, 10, line_no, path)
        values = _floats(fields[1:8], "odometry", line_no, path)
        return OdometryEvent(float(values[6]), tuple(float(v) for v in values[0:3]),
                             (float(values[3]), float(values[4])))

    def _robotlaser(self, fields, line_no: int, path) -> ScanEvent:
        n = self._count(fields, 8, line_no, path, "beam count")
        n_rem = self._count(fields, 9 + n, line_no, path, "remission count")
        base = 10 + n + n_rem
        self._need(fields, base + 14, line_no, path)
        head = _floats(fields[2:7], "laser geometry", line_no, path)
        ranges = self._ranges(fields[9:9 + n], line_no, path)
        tail = _floats(fields[base:base + 12], "pose/timestamp", line_no, path)
        start, resolution, max_range = head[0], head[2], head[3]  # head[1] is the FOV
        scan = LaserScan(ranges, float(start), float(resolution), 0.0,
                         float(max_range) if max_range > 0 else np.inf, float(tail[11]))
        return ScanEvent(float(tail[11]), scan, tuple(float(v) for v in tail[3:6]), line_no)


def iter_carmen(path, *, fov: float | None = None) -> Iterator[LogEvent]:
    """Stream the events of a CARMEN log; see :class:`CarmenReader`.

    Parameters
    ----------
    path : str or Path
        ``.clf``/``.log`` file, plain or gzipped (detected by content).
    fov : float, optional
        FLASER field of view, radians (default pi).
    """
    return CarmenReader(fov).read(path)
