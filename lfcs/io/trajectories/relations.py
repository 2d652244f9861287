"""Reader of Freiburg benchmark relations (Kümmerle et al. 2009).

One relation a line, whitespace separated::

    t1 t2 x y z roll pitch yaw

= the pose of the scan at ``t2`` in the frame of the scan at ``t1``
(metres, radians; ``z``, ``roll``, ``pitch`` are ignored in 2D).  Blank lines
and lines starting ``#`` are skipped.  Anything else malformed is an
:class:`~lfcs.errors.InputError` naming the file, the line and the field: a
missing or extra field, one that is not a number or not finite, a
translation farther than :data:`~lfcs.limits.MAX_COORDINATE` (wrong unit or
corrupt file), a byte that is not UTF-8 text or a damaged gzip stream
(:mod:`lfcs.io.files.textfile`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from lfcs.errors import InputError
from lfcs.io.files.textfile import open_text
from lfcs.limits import MAX_COORDINATE

__all__ = ["Relations", "read_relations", "FIELDS"]

#: The fields of a relations line, in order.
FIELDS = ("t1", "t2", "x", "y", "z", "roll", "pitch", "yaw")


class Relations(NamedTuple):
    """``t1``, ``t2`` (N,) seconds and ``pose`` (N, 3) = (x, y, yaw) of t2 in t1's frame."""

    t1: np.ndarray
    t2: np.ndarray
    pose: np.ndarray


def _shown(text: str) -> str:
    return repr(text if len(text) <= 24 else text[:24] + "...")


def _relation(fields, no: int, path) -> tuple:
    """``(t1, t2, x, y, yaw)`` of one line's fields, or :class:`InputError` naming the field."""
    if len(fields) != len(FIELDS):
        raise InputError(path, f"line {no}: expected 8 fields (t1 t2 x y z roll pitch yaw), "
                               f"got {len(fields)}")
    values = []
    for name, text in zip(FIELDS, fields):
        try:
            value = float(text)
        except ValueError:
            raise InputError(path, f"line {no}: {name} {_shown(text)} is not a number") from None
        if not math.isfinite(value):
            raise InputError(path, f"line {no}: {name} {_shown(text)} is not finite")
        if name in ("x", "y", "z") and abs(value) > MAX_COORDINATE:
            raise InputError(path, f"line {no}: {name} {value:.3g} m is more than "
                                   f"{MAX_COORDINATE:.0e} m: wrong unit or corrupt file?")
        values.append(value)
    return values[0], values[1], values[2], values[3], values[7]


def read_relations(path) -> Relations:
    """Read a relations file (``InputError`` naming the file and line when bad)."""
    rows = []
    with open_text(path) as lines:
        for no, line in enumerate(lines, start=1):
            fields = line.split()
            if fields and not fields[0].startswith("#"):
                rows.append(_relation(fields, no, path))
    if not rows:
        raise InputError(path, "no relations")
    a = np.array(rows, float)
    return Relations(a[:, 0], a[:, 1], a[:, 2:5])
