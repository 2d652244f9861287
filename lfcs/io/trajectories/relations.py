"""Reader of Freiburg benchmark relations (Kümmerle et al. 2009).

One relation a line, whitespace separated::

    t1 t2 x y z roll pitch yaw

= the pose of the scan at ``t2`` in the frame of the scan at ``t1``
(metres, radians; ``z``, ``roll``, ``pitch`` are ignored in 2D).  Blank lines
and lines starting ``#`` are skipped; anything else malformed or non-finite
is an :class:`~lfcs.errors.InputError` naming the file and line.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from lfcs.errors import InputError
from lfcs.io.files.textfile import open_text

__all__ = ["Relations", "read_relations"]


class Relations(NamedTuple):
    """``t1``, ``t2`` (N,) seconds and ``pose`` (N, 3) = (x, y, yaw) of t2 in t1's frame."""

    t1: np.ndarray
    t2: np.ndarray
    pose: np.ndarray


def read_relations(path) -> Relations:
    """Read a relations file (``InputError`` naming the file and line when bad)."""
    rows = []
    try:
        with open_text(path, encoding="ascii", errors="replace") as fh:
            for no, line in enumerate(fh, start=1):
                fields = line.split()
                if not fields or fields[0].startswith("#"):
                    continue
                if len(fields) != 8:
                    raise InputError(path, f"line {no}: expected 8 fields "
                                           f"(t1 t2 x y z roll pitch yaw), got {len(fields)}")
                try:
                    values = [float(v) for v in fields]
                except ValueError:
                    raise InputError(path, f"line {no}: not a number") from None
                if not all(math.isfinite(v) for v in values):
                    raise InputError(path, f"line {no}: non-finite value")
                rows.append((values[0], values[1], values[2], values[3], values[7]))
    except OSError as exc:
        raise InputError(path, f"cannot read: {exc.strerror or exc}") from None
    if not rows:
        raise InputError(path, "no relations")
    a = np.array(rows, float)
    return Relations(a[:, 0], a[:, 1], a[:, 2:5])
