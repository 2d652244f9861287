"""Resource limits: documented caps that turn a hostile or mistaken input into a one-line error.

Each limit has a default and an environment variable to raise (or lower) it;
the error says which limit was hit and how to raise it, instead of running
out of memory or for hours.  See the "Limits" section of ``docs/bad-input.md``.

=====================  ==========================  ==========  ===============================
limit                  environment variable        default     what it bounds
=====================  ==========================  ==========  ===============================
``json_depth``         ``LFCS_MAX_JSON_DEPTH``     64          nesting of any JSON/YAML input
``block_depth``        ``LFCS_MAX_BLOCK_DEPTH``    32          DXF blocks inserted in blocks
``dxf_segments``       ``LFCS_MAX_DXF_SEGMENTS``   2,000,000   segments after expanding INSERTs
``minsert``            ``LFCS_MAX_MINSERT``        100,000     copies of one MINSERT
``audit_cells``        ``LFCS_MAX_AUDIT_CELLS``    2,000,000   grid cells of one audit height
``audit_memory``       ``LFCS_MAX_AUDIT_MEMORY``   2,000       MB an audit is estimated to use
``grid_cells``         ``LFCS_MAX_GRID_CELLS``     100,000,000 pixels of an ``export-grid``
``map_extent``         ``LFCS_MAX_MAP_EXTENT``     100,000     metres: a map/plan's largest side
``sim_scans``          ``LFCS_MAX_SIM_SCANS``      1,000,000   scans of a ``simulate``/``signoff``
``area_vertices``      ``LFCS_MAX_AREA_VERTICES``  1,000,000   vertices of an ``audit --area``
``report_bytes``       ``LFCS_MAX_REPORT_BYTES``   5,000,000   size of an ``lfcs report`` HTML
``line_bytes``         ``LFCS_MAX_LINE_BYTES``     16,000,000  one line of a streamed text file
=====================  ==========================  ==========  ===============================
"""

from __future__ import annotations

import os

from lfcs.errors import InputError

__all__ = ["LIMITS", "limit", "limit_message", "LimitError", "check_limit", "check_extent",
           "MAX_COORDINATE"]

#: name -> (environment variable, default, what is counted, unit)
LIMITS = {
    "json_depth": ("LFCS_MAX_JSON_DEPTH", 64, "JSON nesting depth", "levels"),
    "block_depth": ("LFCS_MAX_BLOCK_DEPTH", 32, "depth of nested block references", "levels"),
    "dxf_segments": ("LFCS_MAX_DXF_SEGMENTS", 2_000_000, "segments after expanding block "
                     "references", "segments"),
    "minsert": ("LFCS_MAX_MINSERT", 100_000, "copies of one MINSERT", "copies"),
    "audit_cells": ("LFCS_MAX_AUDIT_CELLS", 2_000_000, "audit grid cells", "cells"),
    "audit_memory": ("LFCS_MAX_AUDIT_MEMORY", 2_000, "estimated audit memory", "MB"),
    "grid_cells": ("LFCS_MAX_GRID_CELLS", 100_000_000, "occupancy-grid pixels", "pixels"),
    "map_extent": ("LFCS_MAX_MAP_EXTENT", 100_000, "map extent", "m"),
    "sim_scans": ("LFCS_MAX_SIM_SCANS", 1_000_000, "simulated scans", "scans"),
    "area_vertices": ("LFCS_MAX_AREA_VERTICES", 1_000_000, "area polygon vertices", "vertices"),
    "report_bytes": ("LFCS_MAX_REPORT_BYTES", 5_000_000, "HTML report size", "bytes"),
    "line_bytes": ("LFCS_MAX_LINE_BYTES", 16_000_000, "text line length", "bytes"),
}


def limit(name: str) -> int:
    """The current value of limit ``name`` (its environment variable, else the default).

    An environment value that is not a positive integer is ignored (the
    default applies), so a typo cannot lift every limit.
    """
    var, default, _, _ = LIMITS[name]
    text = os.environ.get(var, "").strip().replace("_", "")
    if text.isdigit() and int(text) > 0:
        return int(text)
    return default


def limit_message(name: str, value, detail: str = "") -> str:
    """``"<what> <value> exceeds the limit of <cap> <unit> (...); raise it with VAR=N ..."``."""
    var, _, what, unit = LIMITS[name]
    shown = f"{value:,}" if isinstance(value, int) else f"{value:g}"
    extra = f" ({detail})" if detail else ""
    return (f"{what} {shown} exceeds the limit of {limit(name):,} {unit}{extra}; "
            f"raise it with {var}=N if this is intended")


class LimitError(InputError):
    """An input exceeds a resource limit (exit 2); the message names the limit and its variable."""

    def __init__(self, path, name: str, value, detail: str = ""):
        super().__init__(path, limit_message(name, value, detail))
        self.limit_name = name


#: Coordinates beyond this (metres from the origin) are refused outright: 10,000 km
#: (UTM northings fit), far from where float64 arithmetic on metres breaks down.
MAX_COORDINATE = 1e7


def check_extent(path, points) -> None:
    """Refuse a map or plan with absurd coordinates or a side above ``map_extent``.

    Parameters
    ----------
    path : str or Path or None
        The file, for the message.
    points : array_like, shape (..., 2)
        Every end point, metres.
    """
    import numpy as np

    pts = np.asarray(points, float).reshape(-1, 2)
    if not len(pts):
        return
    if not np.isfinite(pts).all():
        raise InputError(path, "non-finite coordinate (NaN or infinity)")
    far = float(np.abs(pts).max())
    if far > MAX_COORDINATE:
        raise InputError(path, f"a coordinate is {far:.3g} m from the origin (more than "
                               f"{MAX_COORDINATE:.0e} m): wrong unit or corrupt file?")
    side = float((pts.max(0) - pts.min(0)).max())
    if side > limit("map_extent"):
        raise LimitError(path, "map_extent", round(side), "largest side; wrong unit?")


def check_limit(path, name: str, value, detail: str = "") -> None:
    """Raise :class:`LimitError` when ``value`` exceeds limit ``name``."""
    if value > limit(name):
        raise LimitError(path, name, value, detail)
