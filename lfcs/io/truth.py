"""The ground-truth CSV of a simulated run: ``t,x,y,theta`` (seconds, metres, radians).

A trajectory CSV with only the pose columns, so ``lfcs evaluate --truth`` and
:func:`lfcs.io.trajectory.read_trajectory` read it.  Non-finite values are
refused, never written.
"""

from __future__ import annotations

import math

from lfcs.errors import LfcsError
from lfcs.io.atomic import atomic_write

__all__ = ["write_truth_csv"]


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
