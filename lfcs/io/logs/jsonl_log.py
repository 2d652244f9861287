"""The lfcs JSON-lines log: one odometry or scan record per line.

Format (UTF-8, optionally gzipped: detected by its magic bytes)::

    {"type": "odom", "t": 12.5, "pose": [x, y, theta]}
    {"type": "scan", "t": 12.52, "angle_min": -1.5708, "angle_increment": 0.01745,
     "range_min": 0.0, "range_max": 80.0, "ranges": [1.2, null, 3.4]}

Seconds, metres and radians.  ``null`` is an invalid range (read as NaN);
NaN and infinity literals are not JSON and are rejected.  Optional fields:
``twist`` ``[v, omega]`` on odometry records, ``time_increment`` (s/beam)
and ``odom_pose`` ``[x, y, theta]`` on scan records.  Blank lines are
ignored.  :class:`LogRecordModel` is the published schema
(``schemas/lfcs-log-record.v1.schema.json``).

Records must come in time order: a record whose ``t`` is earlier than the
previous one is an :class:`~lfcs.errors.InputError` naming the line, or,
with ``on_backwards="skip"``, skipped and counted, or with ``"pass"`` passed
on to the consumer (counted).
"""

from __future__ import annotations

import gzip
import json
import math
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Iterable, Iterator, Literal, Union

import numpy as np
from pydantic import Field, RootModel, TypeAdapter, ValidationError

from lfcs.errors import InputError
from lfcs.io.files.atomic import atomic_write
from lfcs.io.files.jsonfile import loads_json
from lfcs.io.files.textfile import open_text
from lfcs.models import StrictModel
from lfcs.models import format_validation_error
from lfcs.scans.scan import LaserScan, LogEvent, OdometryEvent, OnBackwards, ScanEvent, TimeOrder

__all__ = ["OdomRecord", "ScanRecord", "LogRecordModel", "JsonlReaderParams", "JsonlReader",
           "read_jsonl_log", "write_jsonl_log", "jsonl_log_writer", "event_record"]

Finite = Annotated[float, Field(allow_inf_nan=False)]
Pose = tuple[Finite, Finite, Finite]


class OdomRecord(StrictModel):
    """An odometry pose ``(x, y, theta)`` (odom frame) at ``t`` seconds."""

    type: Literal["odom"]
    t: Finite = Field(description="seconds")
    pose: Pose = Field(description="x, y (metres), theta (radians), odom frame")
    twist: tuple[Finite, Finite] | None = Field(None, description="v (m/s), omega (rad/s)")


class ScanRecord(StrictModel):
    """A planar laser scan at ``t`` seconds (time of beam 0)."""

    type: Literal["scan"]
    t: Finite = Field(description="seconds")
    angle_min: Finite = Field(description="bearing of beam 0, radians")
    angle_increment: Finite = Field(description="bearing step, radians")
    range_min: Annotated[float, Field(ge=0, allow_inf_nan=False)] = Field(description="metres")
    range_max: Annotated[float, Field(gt=0, allow_inf_nan=False)] | None = Field(
        description="metres; null = unbounded")
    ranges: list[Finite | None] = Field(description="metres; null = no valid return")
    time_increment: Finite = Field(0.0, description="seconds between beams")
    odom_pose: Pose | None = Field(None, description="odometry pose attached to the scan")


class LogRecordModel(RootModel):
    """One line of an lfcs JSON-lines log (an odometry or a scan record)."""

    root: Annotated[Union[OdomRecord, ScanRecord], Field(discriminator="type")]


_RECORD = TypeAdapter(LogRecordModel)


def _event(record, lineno: int) -> LogEvent:
    if isinstance(record, OdomRecord):
        return OdometryEvent(record.t, tuple(record.pose), record.twist)
    ranges = np.array([np.nan if r is None else r for r in record.ranges], dtype=float)
    scan = LaserScan(ranges, record.angle_min, record.angle_increment, record.range_min,
                     math.inf if record.range_max is None else record.range_max, record.t,
                     record.time_increment)
    pose = None if record.odom_pose is None else tuple(record.odom_pose)
    return ScanEvent(record.t, scan, pose, source_line=lineno)


def _parse_line(path, line: str, lineno: int):
    try:
        data = loads_json(line, path)
    except ValueError as exc:
        msg = exc.msg if isinstance(exc, json.JSONDecodeError) else str(exc)
        raise InputError(path, f"line {lineno}: invalid JSON ({msg}); truncated line?") from None
    try:
        return _RECORD.validate_python(data).root
    except ValidationError as err:
        raise InputError(path, f"line {lineno}: {format_validation_error(err)}") from None


def read_jsonl_log(path, *, on_backwards: str = "error",
                   order: TimeOrder | None = None) -> Iterator[LogEvent]:
    """Stream the events of a JSON-lines log, one line at a time.

    Parameters
    ----------
    path : str or Path
        ``.jsonl`` or gzipped ``.jsonl.gz``.
    on_backwards : {"error", "skip", "pass"}
        Policy for a record earlier than the previous one (see
        :class:`~lfcs.scans.scan.TimeOrder`).
    order : TimeOrder, optional
        Pass one to read :attr:`TimeOrder.skipped` afterwards.

    Yields
    ------
    OdometryEvent or ScanEvent
        In file order.  Raises :class:`InputError` naming the line on an
        invalid record.
    """
    path = Path(path)
    order = order or TimeOrder(path, on_backwards)
    with open_text(path) as text:
        for lineno, line in enumerate(text, start=1):
            if not line.strip():
                continue
            record = _parse_line(path, line, lineno)
            if order.accept(record.t, f"line {lineno}"):
                yield _event(record, lineno)


def _finite_or_none(values) -> list:
    return [float(v) if math.isfinite(v) else None for v in np.asarray(values, float).tolist()]


def event_record(event: LogEvent) -> dict:
    """The JSON record (a dict) of one event."""
    if isinstance(event, OdometryEvent):
        rec = {"type": "odom", "t": float(event.t), "pose": [float(v) for v in event.pose]}
        if event.twist is not None:
            rec["twist"] = [float(v) for v in event.twist]
        return rec
    scan = event.scan
    rec = {"type": "scan", "t": float(event.t), "angle_min": float(scan.angle_min),
           "angle_increment": float(scan.angle_increment),
           "range_min": float(scan.range_min),
           "range_max": float(scan.range_max) if math.isfinite(scan.range_max) else None,
           "ranges": _finite_or_none(scan.ranges)}
    if scan.time_increment:
        rec["time_increment"] = float(scan.time_increment)
    if event.odom_pose is not None:
        rec["odom_pose"] = [float(v) for v in event.odom_pose]
    return rec


@contextmanager
def jsonl_log_writer(path):
    """A ``write(event)`` callable appending records to a JSON-lines log written atomically
    (gzipped for ``.gz``, reproducible bytes: no gzip time stamp); the file appears when
    the ``with`` block ends without an error.  Several can be open at once."""
    path = Path(path)
    with atomic_write(path, "wb") as raw:
        gz = path.suffix == ".gz"
        stream = gzip.GzipFile(fileobj=raw, mode="wb", mtime=0, compresslevel=6) if gz else raw

        def write(event: LogEvent) -> None:
            line = json.dumps(event_record(event), allow_nan=False, separators=(",", ":"))
            stream.write(line.encode("utf-8") + b"\n")

        yield write
        if stream is not raw:
            stream.close()


def write_jsonl_log(path, events: Iterable[LogEvent]) -> int:
    """Write events as a JSON-lines log, atomically (gzipped for ``.gz``).

    Returns
    -------
    int
        Records written.
    """
    count = 0
    with jsonl_log_writer(path) as write:
        for event in events:
            write(event)
            count += 1
    return count


class JsonlReaderParams(StrictModel):
    """Parameters of the ``jsonl`` log reader."""

    on_backwards: OnBackwards = "pass"


class JsonlReader:
    """Events of an lfcs JSON-lines log (``.jsonl``, ``.jsonl.gz``), a
    :class:`~lfcs.components.LogReader`.

    After a read, ``skipped`` counts the events dropped under
    ``on_backwards = "skip"`` and ``backwards`` those found going back in time.
    """

    def __init__(self, params: JsonlReaderParams):
        self.params = params
        self.skipped = self.backwards = 0

    def read(self, path):
        order = TimeOrder(path, self.params.on_backwards)
        try:
            yield from read_jsonl_log(path, order=order)
        finally:
            self.skipped, self.backwards = order.skipped, order.backwards
