"""Trajectory CSV (``lfcs run --out``): one row per scan, written atomically.

Header::

    t,x,y,theta,cov_xx,cov_xy,cov_xt,cov_yy,cov_yt,cov_tt,n_extracted,n_matched,nis,lost

``t`` seconds; ``x, y`` metres and ``theta`` radians in the map frame;
``cov_*`` the pose covariance (``t`` = theta; m^2, m rad, rad^2);
``n_extracted`` lines extracted, ``n_matched`` lines matched to the map,
``nis`` their normalized innovation squared, ``lost`` 0/1 (lost-track
monitor).  Floats are written in their shortest round-trip form.

A path ending ``.tum`` is written (and any TUM file read) in the TUM format
instead (:mod:`lfcs.io.trajectories.tum`: ``t x y z qx qy qz qw``, what evo reads):
:func:`trajectory_writer` chooses by suffix, :func:`read_trajectory` by content.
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

__all__ = ["TRAJECTORY_COLUMNS", "trajectory_writer", "write_trajectory", "read_trajectory",
           "is_tum_path"]

TRAJECTORY_COLUMNS = ("t", "x", "y", "theta", "cov_xx", "cov_xy", "cov_xt", "cov_yy", "cov_yt",
                      "cov_tt", "n_extracted", "n_matched", "nis", "lost")
_INT_COLUMNS = {"n_extracted", "n_matched", "lost"}


def is_tum_path(path) -> bool:
    """Whether ``path`` names a TUM trajectory (suffix ``.tum``)."""
    return str(path).lower().endswith(".tum")


@contextlib.contextmanager
def trajectory_writer(path):
    """Stream :class:`~lfcs.localization.pipeline.Estimate` rows into ``path`` atomically:
    the lfcs CSV, or TUM when ``path`` ends ``.tum``.

    Yields ``write(record)``; the file appears only when the block succeeds.
    """
    if is_tum_path(path):
        with tum_writer(path) as write:
            yield write
        return
    with atomic_write(path, "w", encoding="utf-8", newline="") as fh:
        fh.write(",".join(TRAJECTORY_COLUMNS) + "\n")

        def write(rec) -> None:
            c = rec.cov
            if not (math.isfinite(rec.t) and math.isfinite(rec.x) and math.isfinite(rec.y)
                    and math.isfinite(rec.theta) and np.isfinite(c).all()
                    and math.isfinite(float(rec.nis))):
                raise LfcsError(f"t={rec.t!r}: the pose estimate or its covariance is not "
                                "finite (NaN or infinity); check the log's odometry and the "
                                "config's noise parameters (nothing written)")
            fh.write(f"{rec.t!r},{rec.x!r},{rec.y!r},{rec.theta!r},{float(c[0, 0])!r},"
                     f"{float(c[0, 1])!r},{float(c[0, 2])!r},{float(c[1, 1])!r},"
                     f"{float(c[1, 2])!r},{float(c[2, 2])!r},{rec.n_extracted},"
                     f"{rec.n_matched},{float(rec.nis)!r},{int(bool(rec.lost))}\n")

        yield write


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
        return read_tum(path, lines)
    header, rows, numbers = _csv_rows(path, lines)
    data = _numbers(path, header, rows, numbers)
    return {name: (data[:, i].astype(np.int64) if name in _INT_COLUMNS else data[:, i])
            for i, name in enumerate(header)}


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
