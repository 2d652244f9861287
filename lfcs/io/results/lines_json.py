"""The extracted-lines JSON of ``lfcs extract``, streamed scan by scan.

::

    {"scans": [{"t": 976052857.34, "lines": [
        {"rho": 1.07, "alpha": -0.01, "covariance": [[srr, sra], [sar, saa]],
         "n_points": 42, "start": [x, y], "end": [x, y]}, ...]}, ...]}

Sensor frame, metres, radians and seconds; ``(rho, alpha)`` follow
:mod:`lfcs.geometry` (``rho >= 0``, ``u(alpha)`` from the sensor to the line).
:class:`LinesJsonWriter` writes to a temporary file and renames it on
success (nothing is left behind on error) and holds one scan at a time.
:func:`read_lines_json` loads and validates a file (small files; tests,
tools).
"""

from __future__ import annotations

import json
import math

from pydantic import Field

from lfcs.features import ObservedLines
from lfcs.io.files.atomic import atomic_write
from lfcs.io.files.jsonfile import load_json, validate_model
from lfcs.models import StrictModel

__all__ = ["ExtractedLineModel", "ExtractedScanModel", "LinesFileModel", "LinesJsonWriter",
           "scan_record", "read_lines_json"]

Vec2 = tuple[float, float]


class ExtractedLineModel(StrictModel):
    """One line observed in a scan (sensor frame)."""

    rho: float = Field(ge=0, description="distance of the line from the sensor, metres")
    alpha: float = Field(ge=-math.pi, le=math.pi, description="direction of the foot, radians")
    covariance: tuple[Vec2, Vec2] = Field(description="covariance of (rho, alpha)")
    n_points: int = Field(ge=2, description="supporting scan points")
    start: Vec2 = Field(description="first supporting point projected on the line [x, y], metres")
    end: Vec2 = Field(description="last supporting point projected on the line [x, y], metres")


class ExtractedScanModel(StrictModel):
    """The lines of one scan."""

    t: float = Field(description="scan time, seconds")
    lines: list[ExtractedLineModel]


class LinesFileModel(StrictModel):
    """Output of ``lfcs extract``: the lines of every scan, in log order."""

    scans: list[ExtractedScanModel]


def scan_record(t: float, lines: ObservedLines) -> dict:
    """The JSON object of one scan (plain floats)."""
    out = []
    for k in range(len(lines)):
        c = lines.covariance[k]
        out.append({"rho": float(lines.rho[k]), "alpha": float(lines.alpha[k]),
                    "covariance": [[float(c[0, 0]), float(c[0, 1])],
                                   [float(c[1, 0]), float(c[1, 1])]],
                    "n_points": int(lines.n_points[k]),
                    "start": [float(v) for v in lines.start[k]],
                    "end": [float(v) for v in lines.end[k]]})
    return {"t": float(t), "lines": out}


class LinesJsonWriter:
    """Context manager streaming scans into ``path`` atomically.

    Example
    -------
    >>> with LinesJsonWriter(path) as out:         # doctest: +SKIP
    ...     out.write(event.t, lines)
    """

    def __init__(self, path):
        self.path = path
        self.count = 0
        self._ctx = None
        self._fh = None

    def __enter__(self) -> "LinesJsonWriter":
        self._ctx = atomic_write(self.path, "w", encoding="utf-8", newline="\n")
        self._fh = self._ctx.__enter__()
        self._fh.write('{"scans": [')
        return self

    def write(self, t: float, lines: ObservedLines) -> None:
        """Append one scan (one line of text per scan)."""
        text = json.dumps(scan_record(t, lines), allow_nan=False, separators=(", ", ": "))
        self._fh.write(("\n  " if self.count == 0 else ",\n  ") + text)
        self.count += 1

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self._fh.write("\n]}\n" if self.count else "]}\n")
        return self._ctx.__exit__(exc_type, exc, tb)


def read_lines_json(path) -> LinesFileModel:
    """Load and validate an extracted-lines file (:class:`~lfcs.errors.InputError` if bad)."""
    return validate_model(LinesFileModel, load_json(path), path)
