"""TUM trajectories: ``timestamp tx ty tz qx qy qz qw``, one pose a line, space-separated.

The format evo (``evo_traj tum``, ``evo_ape tum``) and most SLAM tools read and
write: seconds, metres, a unit quaternion (x, y, z, w).  lfcs's poses are
planar, so ``tz = 0`` and the quaternion is the rotation by ``theta`` about z;
reading takes the yaw of any unit quaternion (the roll and pitch are dropped).
Lines starting ``#`` are comments.  Non-finite values are refused, never written.
"""

from __future__ import annotations

import contextlib
import math

import numpy as np

from lfcs.errors import InputError, LfcsError
from lfcs.io.files.atomic import atomic_write

__all__ = ["TUM_HEADER", "tum_writer", "read_tum", "yaw_quaternion", "quaternion_yaw"]

TUM_HEADER = "# timestamp tx ty tz qx qy qz qw"


def yaw_quaternion(theta: float) -> tuple[float, float, float, float]:
    """The unit quaternion ``(qx, qy, qz, qw)`` of a rotation by ``theta`` (radians) about z."""
    return 0.0, 0.0, math.sin(theta / 2.0), math.cos(theta / 2.0)


def quaternion_yaw(qx, qy, qz, qw):
    """Yaw (radians, in (-pi, pi]) of quaternions ``(qx, qy, qz, qw)`` (arrays or floats)."""
    return np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


@contextlib.contextmanager
def tum_writer(path):
    """Stream :class:`~lfcs.localization.records.Estimate` rows into ``path`` atomically.

    Yields ``write(record)``; the file appears only when the block succeeds.
    """
    with atomic_write(path, "w", encoding="utf-8", newline="") as fh:
        fh.write(TUM_HEADER + "\n")

        def write(rec) -> None:
            if not (math.isfinite(rec.t) and math.isfinite(rec.x) and math.isfinite(rec.y)
                    and math.isfinite(rec.theta)):
                raise LfcsError(f"t={rec.t!r}: the pose estimate is not finite (NaN or "
                                "infinity); nothing written")
            qx, qy, qz, qw = yaw_quaternion(rec.theta)
            fh.write(f"{rec.t!r} {rec.x!r} {rec.y!r} 0.0 {qx!r} {qy!r} {qz!r} {qw!r}\n")

        yield write


def _rows(path, lines):
    rows = []
    for number, line in enumerate(lines, 1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        fields = text.split()
        if len(fields) != 8:
            raise InputError(path, f"line {number}: a TUM pose has 8 fields "
                                   f"(timestamp tx ty tz qx qy qz qw), not {len(fields)}")
        try:
            values = [float(f) for f in fields]
        except ValueError:
            raise InputError(path, f"line {number}: TUM fields must be numbers") from None
        if not all(math.isfinite(v) for v in values):
            raise InputError(path, f"line {number}: non-finite value (NaN or infinity)")
        if abs(math.fsum(v * v for v in values[4:]) - 1.0) > 1e-3:
            raise InputError(path, f"line {number}: the quaternion is not a unit quaternion")
        rows.append(values)
    return rows


def read_tum(path, lines) -> dict:
    """Columns ``t, x, y, theta`` (arrays) of a TUM trajectory, from its text ``lines``.

    ``InputError`` naming ``path`` (and the line) when a line is not a pose.
    """
    rows = np.array(_rows(path, lines), float).reshape(-1, 8)
    return {"t": rows[:, 0], "x": rows[:, 1], "y": rows[:, 2],
            "theta": quaternion_yaw(rows[:, 4], rows[:, 5], rows[:, 6], rows[:, 7])}
