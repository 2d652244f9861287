"""Trajectory CSV (``lfcs run --out``): one row per scan, written atomically.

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
    """Columns of a trajectory CSV as arrays (``InputError`` naming the file when bad); a
    TUM file gives ``t, x, y, theta``.

    Always has ``status`` (str array): read, or derived from ``lost`` for files
    written before that column, ``tracking`` for TUM (module docstring).
    """
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            lines = fh.readlines()
    except OSError as exc:
        raise InputError(path, f"cannot read: {exc.strerror or exc}") from None
    if is_tum_path(path) or _looks_tum(lines):
        cols = read_tum(path, lines)
        cols["status"] = np.full(len(cols["t"]), TRACKING)
        return cols
    rows = list(csv.reader(lines))
    if not rows or tuple(rows[0][:4]) != TRAJECTORY_COLUMNS[:4]:
        raise InputError(path, "not a trajectory CSV (header must start t,x,y,theta)")
    header = rows[0]
    if any(len(r) != len(header) for r in rows[1:]):
        raise InputError(path, "trajectory rows must be numbers, one per header column")
    text = [i for i, name in enumerate(header) if name in _TEXT_COLUMNS]
    numeric = [i for i in range(len(header)) if i not in text]
    try:
        data = np.array([[r[i] for i in numeric] for r in rows[1:]], dtype=float)
    except ValueError:
        raise InputError(path, "trajectory rows must be numbers, one per header column") from None
    data = data.reshape(-1, len(numeric))
    cols = {header[i]: (data[:, k].astype(np.int64) if header[i] in _INT_COLUMNS
                        else data[:, k]) for k, i in enumerate(numeric)}
    for i in text:
        cols[header[i]] = np.array([r[i] for r in rows[1:]], dtype=object).astype(str)
    cols["status"] = _status(path, cols)
    return cols


def _status(path, cols) -> np.ndarray:
    """The ``status`` column, checked against ``lost``, or derived from it."""
    lost = cols.get("lost")
    if "status" not in cols:
        n = len(cols["t"])
        if lost is None:
            return np.full(n, TRACKING)
        return np.where(lost != 0, LOST, TRACKING)
    status = cols["status"]
    bad = np.flatnonzero(~np.isin(status, STATUSES))
    if bad.size:
        raise InputError(path, f"line {bad[0] + 2}: status {str(status[bad[0]])[:40]!r} is "
                               f"not one of {', '.join(STATUSES)}")
    if lost is not None:
        off = np.flatnonzero((lost != 0) != (status != TRACKING))
        if off.size:
            raise InputError(path, f"line {off[0] + 2}: lost={lost[off[0]]} disagrees with "
                                   f"status {str(status[off[0]])!r}")
    return status


def tracked_rows(cols) -> np.ndarray:
    """Boolean mask (n,) of the rows whose status is ``tracking``."""
    return np.asarray(cols["status"]) == TRACKING
