"""How many scans a log holds, counted cheaply before reading it (for progress totals).

A byte-level pass for text logs (CARMEN laser lines, JSON-lines scan records; gzipped
or not) and the message counts a ROS bag's index already holds.  ``None`` when the
kind is not one counted here or the file cannot be counted (the reader then reports
the problem itself): a total is a courtesy, never a check.
"""

from __future__ import annotations

import gzip
from pathlib import Path

__all__ = ["count_scans"]

_CARMEN_LASER = (b"FLASER ", b"RLASER ", b"RAWLASER", b"ROBOTLASER")
_JSONL_SCAN = (b'"type":"scan"', b'"type": "scan"')
_CHUNK = 1 << 20


def _open_bytes(path: Path):
    with open(path, "rb") as fh:
        gz = fh.read(2) == b"\x1f\x8b"
    return gzip.open(path, "rb") if gz else open(path, "rb")


def _count_lines(path: Path, starts: tuple, anywhere: tuple) -> int:
    n, tail = 0, b""
    with _open_bytes(path) as fh:
        while chunk := fh.read(_CHUNK):
            lines = (tail + chunk).split(b"\n")
            tail = lines.pop()
            n += sum(1 for line in lines if line.startswith(starts)
                     or any(s in line for s in anywhere))
    if tail.startswith(starts) or any(s in tail for s in anywhere):
        n += 1
    return n


def count_scans(path) -> int | None:
    """Scans in the log at ``path``, or ``None`` when not counted here (see module doc)."""
    path = Path(path)
    name = path.name.lower()
    try:
        if name.endswith(".bag") or (path / "metadata.yaml").is_file():
            from lfcs.io.logs.rosbag import bag_scan_count

            return bag_scan_count(path)
        if name.endswith((".jsonl", ".jsonl.gz")):
            return _count_lines(path, (), _JSONL_SCAN)
        if name.endswith((".clf", ".clf.gz", ".log", ".log.gz")):
            return _count_lines(path, _CARMEN_LASER, ())
    except Exception:  # noqa: BLE001 -- a total is a courtesy: the reader reports problems
        return None
    return None
