"""Trajectory CSV (``lfcs run -o``): one row per scan, written atomically.

Header::

    t,x,y,theta,cov_xx,cov_xy,cov_xt,cov_yy,cov_yt,cov_tt,n_extracted,n_matched,nis,lost,status

``t`` seconds; ``x, y`` metres and ``theta`` radians in the map frame;
``cov_*`` the pose covariance (``t`` = theta; m^2, m rad, rad^2);
``n_extracted`` lines extracted, ``n_matched`` lines matched to the map,
``nis`` their normalized innovation squared, ``lost`` 0/1 (the track is not
trusted: ``status`` is not ``tracking``), ``status`` one of
:data:`~lfcs.localization.records.STATUSES`: ``tracking``, ``unconfirmed``
(``lfcs run --global`` before a pose is confirmed: the pose is the filter's
guess, not a localization) or ``lost`` (the monitor lost the track).  Floats
are written in their shortest round-trip form.

Files written before the ``status`` column (header ending ``lost``) read as
``status = lost`` where ``lost`` is 1, else ``tracking``; a CSV with only
``t,x,y,theta`` (a truth) reads as tracking throughout.

A path ending ``.tum`` is written (and any TUM file read) in the TUM format
instead (:mod:`lfcs.io.trajectories.tum`: ``t x y z qx qy qz qw``, what evo reads):
:func:`trajectory_writer` chooses by suffix, :func:`read_trajectory` by content.
TUM has no status: it holds the tracked rows only, and reads as tracking.
"""

from __future__ import annotations

import contextlib
import csv
import math

import numpy as np

from lfcs.errors import InputError, LfcsError
from lfcs.io.files.atomic import atomic_write
from lfcs.io.files.textfile import is_number, open_text
from lfcs.io.trajectories.tum import read_tum, tum_writer
from lfcs.localization.records import LOST, STATUSES, TRACKING

__all__ = ["TRAJECTORY_COLUMNS", "trajectory_writer", "write_trajectory", "read_trajectory",
           "tracked_rows", "is_tum_path"]

TRAJECTORY_COLUMNS = ("t", "x", "y", "theta", "cov_xx", "cov_xy", "cov_xt", "cov_yy", "cov_yt",
                      "cov_tt", "n_extracted", "n_matched", "nis", "lost", "status")
_INT_COLUMNS = {"n_extracted", "n_matched", "lost"}
_TEXT_COLUMNS = {"status"}


def _status_of(rec) -> str:
    """An estimate's status (from ``lost`` when it has none); ``LfcsError`` when unknown."""
    status = getattr(rec, "status", LOST if rec.lost else TRACKING)
    if status not in STATUSES:
        raise LfcsError(f"t={rec.t!r}: unknown track status {status!r} (nothing written)")
    return status


def _row(rec) -> str:
    """One CSV line of an estimate (``LfcsError`` when a number is not finite)."""
    c = rec.cov
    if not (math.isfinite(rec.t) and math.isfinite(rec.x) and math.isfinite(rec.y)
            and math.isfinite(rec.theta) and np.isfinite(c).all()
            and math.isfinite(float(rec.nis))):
        raise LfcsError(f"t={rec.t!r}: the pose estimate or its covariance is not "
                        "finite (NaN or infinity); check the log's odometry and the "
                        "config's noise parameters (nothing written)")
    status = _status_of(rec)
    return (f"{float(rec.t)!r},{float(rec.x)!r},{float(rec.y)!r},{float(rec.theta)!r},"
            f"{float(c[0, 0])!r},"
            f"{float(c[0, 1])!r},{float(c[0, 2])!r},{float(c[1, 1])!r},"
            f"{float(c[1, 2])!r},{float(c[2, 2])!r},{int(rec.n_extracted)},"
            f"{int(rec.n_matched)},{float(rec.nis)!r},{int(status != TRACKING)},{status}\n")


def is_tum_path(path) -> bool:
    """Whether ``path`` names a TUM trajectory (suffix ``.tum``)."""
    return str(path).lower().endswith(".tum")


@contextlib.contextmanager
def trajectory_writer(path):
    """Stream :class:`~lfcs.localization.records.Estimate` rows into ``path`` atomically:
    the lfcs CSV, or TUM (the tracked rows only) when ``path`` ends ``.tum``.

    Yields ``write(record)``; the file appears only when the block succeeds.
    """
    if is_tum_path(path):
        with tum_writer(path) as write:     # no status in TUM: the tracked rows only
            yield lambda rec: write(rec) if _status_of(rec) == TRACKING else None
        return
    with atomic_write(path, "w", encoding="utf-8", newline="") as fh:
        fh.write(",".join(TRAJECTORY_COLUMNS) + "\n")
        yield lambda rec: fh.write(_row(rec))


def write_trajectory(path, records) -> int:
    """Write all ``records``; returns how many rows."""
    n = 0
    with trajectory_writer(path) as write:
        for rec in records:
            write(rec)
            n += 1
    return n


def _looks_tum(lines) -> bool:
    """A ``#`` comment first, or a first line of 8 space-separated fields (no commas)."""
    first = next((line.strip() for line in lines if line.strip()), "")
    return first.startswith("#") or ("," not in first and len(first.split()) == 8)


def read_trajectory(path) -> dict:
    """Columns of a trajectory CSV as arrays (plain or gzipped); a TUM file (suffix
    ``.tum``, or its content) gives ``t, x, y, theta`` (:mod:`lfcs.io.trajectories.tum`).
    Always has ``status`` (str array): read, or derived from ``lost`` for files written
    before that column, ``tracking`` for TUM (module docstring).

    :class:`InputError` naming the file and the line when the header does not
    start ``t,x,y,theta`` or repeats a column, a row has another number of
    values than the header, a value is not a finite number, a count column
    (``n_extracted``, ``n_matched``, ``lost``) is not a whole number, or the
    file is not UTF-8 text or a sound gzip stream (:mod:`lfcs.io.files.textfile`).
    Blank lines are skipped.
    """
    with open_text(path) as text:
        lines = list(text)
    if is_tum_path(path) or _looks_tum(lines):
        cols = read_tum(path, lines)
        cols["status"] = np.full(len(cols["t"]), TRACKING)
        return cols
    header, rows, numbers = _csv_rows(path, lines)
    text = [k for k, name in enumerate(header) if name in _TEXT_COLUMNS]
    numeric = [k for k in range(len(header)) if k not in text]
    data = _numbers(path, [header[k] for k in numeric], [[r[k] for k in numeric] for r in rows],
                    numbers)
    cols = {header[k]: (data[:, i].astype(np.int64) if header[k] in _INT_COLUMNS else data[:, i])
            for i, k in enumerate(numeric)}
    for k in text:
        cols[header[k]] = np.array([r[k] for r in rows], dtype=object).astype(str)
    cols["status"] = _status(path, cols, numbers)
    return cols


def _status(path, cols, lines) -> np.ndarray:
    """The ``status`` column, checked against ``lost``, or derived from it (``lines``: the
    file line of each row)."""
    lost = cols.get("lost")
    if "status" not in cols:
        n = len(cols["t"])
        if lost is None:
            return np.full(n, TRACKING)
        return np.where(lost != 0, LOST, TRACKING)
    status = cols["status"]
    bad = np.flatnonzero(~np.isin(status, STATUSES))
    if bad.size:
        raise InputError(path, f"line {lines[bad[0]]}: status {str(status[bad[0]])[:40]!r} is "
                               f"not one of {', '.join(STATUSES)}")
    if lost is not None:
        off = np.flatnonzero((lost != 0) != (status != TRACKING))
        if off.size:
            raise InputError(path, f"line {lines[off[0]]}: lost={lost[off[0]]} disagrees with "
                                   f"status {str(status[off[0]])!r}")
    return status


def tracked_rows(cols) -> np.ndarray:
    """Boolean mask (n,) of the rows whose status is ``tracking``."""
    return np.asarray(cols["status"]) == TRACKING


def _csv_rows(path, lines):
    """``(header, rows, line numbers)`` of a trajectory CSV's text ``lines``, shapes checked."""
    reader = csv.reader(lines)
    try:
        header = next(reader, None)
        if header is None or tuple(header[:4]) != TRAJECTORY_COLUMNS[:4]:
            raise InputError(path, "not a trajectory CSV (header must start t,x,y,theta)")
        twice = [name for k, name in enumerate(header) if name in header[:k]]
        if twice:
            raise InputError(path, f"line 1: column {twice[0]!r} appears twice")
        rows, numbers = [], []
        for row in reader:
            if not row:
                continue
            if len(row) != len(header):
                raise InputError(path, f"line {reader.line_num}: {len(row)} values, the "
                                       f"header has {len(header)} columns")
            rows.append(row)
            numbers.append(reader.line_num)
    except csv.Error as exc:
        raise InputError(path, f"line {reader.line_num}: not CSV ({exc})") from None
    return header, rows, numbers


def _numbers(path, header, rows, lines) -> np.ndarray:
    """The rows as a finite float array (n, columns); counts whole numbers."""
    try:
        data = np.array(rows, dtype=float).reshape(len(rows), len(header))
    except ValueError:
        data = None
    if data is None or not np.isfinite(data).all():
        for row, no in zip(rows, lines):
            for name, text in zip(header, row):
                if not (is_number(text) and math.isfinite(float(text))):
                    shown = text if len(text) <= 24 else text[:24] + "..."
                    raise InputError(path, f"line {no}: {name} {shown!r} is not a finite "
                                           "number")
        data = np.array([[float(v) for v in row] for row in rows]).reshape(-1, len(header))
    for i, name in enumerate(header):
        if name in _INT_COLUMNS:
            v = data[:, i]
            bad = np.flatnonzero((v != np.round(v)) | (np.abs(v) > 2**53))
            if bad.size:
                raise InputError(path, f"line {lines[bad[0]]}: {name} {float(v[bad[0]])!r} is "
                                       "not a whole number")
    return data
