"""Streaming reader of the one-scan-per-line text format (``.scans.txt[.gz]``).

Grammar (metres, radians, seconds), one scan a line::

    stamp angle_min angle_increment range_min range_max n r_0 .. r_{n-1}

Non-finite ranges are written as ``0`` (no return).  Blank lines and lines
starting with ``#`` carry no scan.  The file may be gzipped (detected by its
magic bytes, whatever its name).  Every bad line -- too few or too many
fields, a non-number, ``NaN``/``inf``, a negative range, ``range_max <=
range_min``, a stamp going back in time -- is an :class:`~lfcs.errors.InputError`
naming the file and the line; a truncated gzip stream and a byte that is not
UTF-8 text (:mod:`lfcs.io.files.textfile`) likewise.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Iterator

import numpy as np

from lfcs.errors import InputError
from lfcs.io.files.textfile import is_number, open_text
from lfcs.scans.scan import LaserScan, ScanEvent

__all__ = ["SUFFIXES", "ScanTextReader", "read_scans_text", "parse_scan_line"]

SUFFIXES = (".scans.txt", ".scans.txt.gz")
_HEADER = 6




def parse_scan_line(line: str) -> tuple[float, LaserScan]:
    """One data line to ``(stamp, LaserScan)``; ``ValueError`` says what is wrong.

    Parameters
    ----------
    line : str
        ``stamp angle_min angle_increment range_min range_max n r_0 .. r_{n-1}``.

    Returns
    -------
    stamp : float
        Seconds.
    scan : LaserScan
    """
    fields = line.split()
    if len(fields) < _HEADER:
        raise ValueError(f"expected at least {_HEADER} fields "
                         "(stamp angle_min angle_increment range_min range_max n), "
                         f"got {len(fields)}")
    try:
        head = [float(v) for v in fields[:5]]
    except ValueError:
        raise ValueError(f"header field is not a number in {' '.join(fields[:5])!r}") from None
    if not all(math.isfinite(v) for v in head):
        raise ValueError(f"non-finite header value in {' '.join(fields[:5])!r}")
    try:
        n = int(fields[5])
    except ValueError:
        raise ValueError(f"beam count {fields[5]!r} is not an integer") from None
    if n < 0 or len(fields) != _HEADER + n:
        raise ValueError(f"beam count says {n} ranges, line has {len(fields) - _HEADER} "
                         "(truncated line?)" if n >= 0 else f"negative beam count {n}")
    stamp, angle_min, angle_increment, range_min, range_max = head
    if range_min < 0 or range_max <= range_min:
        raise ValueError(f"bad range interval [{range_min}, {range_max}]")
    ranges = _parse_ranges(fields[_HEADER:])
    return stamp, LaserScan(ranges, angle_min, angle_increment, range_min, range_max, stamp)


def _parse_ranges(texts) -> np.ndarray:
    """Finite, non-negative ranges (metres); ``ValueError`` names the first bad one."""
    try:
        ranges = np.array(texts, dtype=float)
    except ValueError:
        bad = next(v for v in texts if not is_number(v))
        raise ValueError(f"range {bad!r} is not a number") from None
    if not np.all(np.isfinite(ranges)):
        k = int(np.flatnonzero(~np.isfinite(ranges))[0])
        raise ValueError(f"range {k} is {texts[k]!r}: the format writes non-finite ranges as 0")
    if np.any(ranges < 0):
        k = int(np.flatnonzero(ranges < 0)[0])
        raise ValueError(f"range {k} is negative ({ranges[k]})")
    return ranges




def read_scans_text(path) -> Iterator[ScanEvent]:
    """Stream the scans of a ``.scans.txt`` / ``.scans.txt.gz`` file.

    Parameters
    ----------
    path : str or Path

    Yields
    ------
    ScanEvent
        ``t`` = stamp (seconds), ``source_line`` = 1-based line number.

    Raises
    ------
    InputError
        Naming the file and line of the first bad line.
    """
    path = Path(path)
    previous = -math.inf
    with open_text(path) as fh:
        for lineno, line in enumerate(fh, start=1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            try:
                stamp, scan = parse_scan_line(text)
            except ValueError as exc:
                raise InputError(path, f"line {lineno}: {exc}") from None
            if stamp < previous:
                raise InputError(path, f"line {lineno}: stamp {stamp} is earlier than "
                                       f"the previous scan's {previous}")
            previous = stamp
            yield ScanEvent(stamp, scan, None, lineno)


class ScanTextReader:
    """The ``scans-text`` log reader (a :class:`~lfcs.components.LogReader`)."""

    def read(self, path) -> Iterator[ScanEvent]:
        """Stream the file's scans; see :func:`read_scans_text`."""
        return read_scans_text(path)
