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
    """Columns of a trajectory CSV as arrays (``InputError`` naming the file when bad); a
    TUM file gives ``t, x, y, theta``."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            lines = fh.readlines()
    except OSError as exc:
        raise InputError(path, f"cannot read: {exc.strerror or exc}") from None
    if is_tum_path(path) or _looks_tum(lines):
        return read_tum(path, lines)
    rows = list(csv.reader(lines))
    if not rows or tuple(rows[0][:4]) != TRAJECTORY_COLUMNS[:4]:
        raise InputError(path, "not a trajectory CSV (header must start t,x,y,theta)")
    header = rows[0]
    try:
        data = np.array(rows[1:], dtype=float).reshape(-1, len(header))
    except ValueError:
        raise InputError(path, "trajectory rows must be numbers, one per header column") from None
    return {name: (data[:, i].astype(np.int64) if name in _INT_COLUMNS else data[:, i])
            for i, name in enumerate(header)}
