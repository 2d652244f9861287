"""The ground-truth CSV of a simulated run: ``t,x,y,theta`` (seconds, metres, radians).

A trajectory CSV with only the pose columns, so ``lfcs evaluate --truth`` and
:func:`lfcs.io.trajectories.trajectory.read_trajectory` read it.  Non-finite values are
refused, never written.
"""

from __future__ import annotations

import math

import numpy as np

from lfcs.errors import InputError, LfcsError
from lfcs.io.files.atomic import atomic_write
from lfcs.limits import MAX_COORDINATE

__all__ = ["write_truth_csv", "read_truth", "pose_columns"]


def write_truth_csv(path, rows) -> int:
    """Write ``(t, x, y, theta)`` rows atomically; returns how many."""
    n = 0
    with atomic_write(path, "w", encoding="utf-8", newline="") as fh:
        fh.write("t,x,y,theta\n")
        for row in rows:
            if not all(math.isfinite(v) for v in row):
                raise LfcsError(f"{path}: a truth pose is not finite (nothing written)")
            fh.write(",".join(repr(float(v)) for v in row) + "\n")
            n += 1
    return n


def pose_columns(cols, path):
    """Times (n,) and poses (n, 3) of a trajectory CSV's columns (``read_trajectory``).

    :class:`InputError` naming ``path`` when a column of ``t,x,y,theta`` is
    missing, a value is not finite, a position is farther than
    :data:`~lfcs.limits.MAX_COORDINATE` from the origin (wrong unit or corrupt
    file) or the times go backwards.
    """
    if not {"t", "x", "y", "theta"} <= set(cols):
        raise InputError(path, "a trajectory CSV needs the columns t,x,y,theta")
    t = cols["t"]
    poses = np.stack([cols["x"], cols["y"], cols["theta"]], axis=1)
    if not (np.isfinite(t).all() and np.isfinite(poses).all()):
        raise InputError(path, "non-finite time or pose (NaN or infinity)")
    far = np.flatnonzero(np.abs(poses[:, :2]).max(axis=1, initial=0.0) > MAX_COORDINATE)
    if far.size:
        raise InputError(path, f"the pose at t={float(t[far[0]])!r} is more than "
                               f"{MAX_COORDINATE:.0e} m from the origin: wrong unit or corrupt "
                               "file?")
    if (np.diff(t) < 0).any():
        raise InputError(path, "times go backwards (must be sorted)")
    return t, poses


def read_truth(path):
    """Times (n,) and poses (n, 3) of a truth (or trajectory) CSV, sorted by time.

    :class:`InputError` naming ``path`` when it has no row, or as
    :func:`pose_columns`.
    """
    from lfcs.io.trajectories.trajectory import read_trajectory

    t, poses = pose_columns(read_trajectory(path), path)
    if t.size == 0:
        raise InputError(path, "no truth pose (header only)")
    return t, poses
