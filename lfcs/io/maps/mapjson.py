"""The native JSON line map (``lfcs-map`` version 1), read and written losslessly.

::

    {"$schema": "urn:lfcs:schema:map:1", "format": "lfcs-map", "version": 1,
     "units": "m", "frame": "map", "meta": {...},
     "lines": [{"start": [x, y], "end": [x, y], "normal": [nx, ny],
                "rho": r, "alpha": a, "covariance": [[srr, sra], [sar, saa]],
                "z": [z_min, z_max], "layer": "...", "handle": "...",
                "transparent": false, "two_sided": false}, ...]}

Heights use ``null`` for an unbounded end.  Floats are written in their
shortest round-trip form, so write -> read -> write is byte-identical.
"""

from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from pydantic import ConfigDict, Field, model_validator

from lfcs.errors import InputError
from lfcs.geometry import angle_diff
from lfcs.io.files.atomic import atomic_write_text
from lfcs.io.files.jsonfile import dump_json, load_json, validate_model
from lfcs.linemap import LineMap
from lfcs.models import StrictModel

__all__ = ["MAP_SCHEMA_ID", "MapLineModel", "MapFileModel", "map_to_dict", "map_from_model",
           "read_map", "map_from_data", "is_map_document", "write_map", "dumps_map"]

MAP_SCHEMA_ID = "urn:lfcs:schema:map:1"
_TOL = 1e-6

Finite = Field(allow_inf_nan=False)
Vec2 = tuple[float, float]


class MapLineModel(StrictModel):
    """One oriented map line (a wall face). Metres and radians."""

    start: Vec2 = Field(description="segment start [x, y], metres")
    end: Vec2 = Field(description="segment end [x, y], metres")
    normal: Vec2 = Field(description="unit normal towards free space")
    rho: float = Field(description="oriented line distance parameter, metres")
    alpha: float = Field(ge=-math.pi, le=math.pi, description="oriented line angle, radians")
    covariance: tuple[Vec2, Vec2] = Field(description="covariance of (rho, alpha)")
    z: tuple[Optional[float], Optional[float]] = Field(
        (None, None), description="height interval [z_min, z_max], metres; null = unbounded")
    layer: str = "0"
    handle: str = ""
    transparent: bool = False
    two_sided: bool = False

    @model_validator(mode="after")
    def _consistent(self):
        nx, ny = self.normal
        if abs(math.hypot(nx, ny) - 1.0) > _TOL:
            raise ValueError(f"normal {list(self.normal)} is not a unit vector")
        if math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1]) == 0.0:
            raise ValueError("zero-length segment")
        if abs(angle_diff(math.atan2(-ny, -nx), self.alpha)) > _TOL:
            raise ValueError(f"alpha {self.alpha} does not match normal {list(self.normal)}")
        rho = -(self.start[0] * nx + self.start[1] * ny)
        if abs(rho - self.rho) > _TOL * max(1.0, abs(rho)):
            raise ValueError(f"rho {self.rho} does not match start and normal (expected {rho})")
        (a, b), (c, d) = self.covariance
        if abs(b - c) > _TOL * max(abs(b), abs(c), 1e-300) or a < 0 or d < 0 or a * d - b * c < -_TOL * max(a * d, 1e-300):
            raise ValueError("covariance is not symmetric positive semi-definite")
        lo, hi = self.z
        if lo is not None and hi is not None and lo > hi:
            raise ValueError(f"z_min {lo} is above z_max {hi}")
        return self


class MapFileModel(StrictModel):
    """A native lfcs line map file."""

    model_config = ConfigDict(populate_by_name=True)

    schema_: Literal["urn:lfcs:schema:map:1"] = Field(MAP_SCHEMA_ID, alias="$schema")
    format: Literal["lfcs-map"] = "lfcs-map"
    version: Literal[1] = 1
    units: Literal["m"] = "m"
    frame: str = "map"
    meta: dict = Field(default_factory=dict, description="provenance, free-form")
    lines: list[MapLineModel]


def _z_out(v: float):
    return None if math.isinf(v) else float(v)


def map_to_dict(linemap: LineMap) -> dict:
    """The JSON-ready dict of a map (key order fixed)."""
    lines = []
    for i in range(len(linemap)):
        cov = linemap.covariance[i]
        lines.append({
            "start": linemap.start[i].tolist(), "end": linemap.end[i].tolist(),
            "normal": linemap.normal[i].tolist(),
            "rho": float(linemap.rho[i]), "alpha": float(linemap.alpha[i]),
            "covariance": cov.tolist(),
            "z": [_z_out(linemap.z[i, 0]), _z_out(linemap.z[i, 1])],
            "layer": str(linemap.layer[i]), "handle": str(linemap.handle[i]),
            "transparent": bool(linemap.transparent[i]), "two_sided": bool(linemap.two_sided[i]),
        })
    meta = {k: v for k, v in linemap.meta.items() if _jsonable(v)}
    return {"$schema": MAP_SCHEMA_ID, "format": "lfcs-map", "version": 1, "units": "m",
            "frame": "map", "meta": meta, "lines": lines}


def _jsonable(value) -> bool:
    return isinstance(value, (str, int, float, bool, type(None), list, dict)) and not (
        isinstance(value, float) and not math.isfinite(value))


def map_from_model(model: MapFileModel) -> LineMap:
    """A :class:`LineMap` from a validated file model (values kept bit-exact)."""
    lines = model.lines
    n = len(lines)
    z = np.array([[(-np.inf if l.z[0] is None else l.z[0]), (np.inf if l.z[1] is None else l.z[1])]
                  for l in lines]).reshape(n, 2)
    return LineMap(
        start=np.array([l.start for l in lines]).reshape(n, 2),
        end=np.array([l.end for l in lines]).reshape(n, 2),
        normal=np.array([l.normal for l in lines]).reshape(n, 2),
        rho=np.array([l.rho for l in lines]), alpha=np.array([l.alpha for l in lines]),
        covariance=np.array([l.covariance for l in lines]).reshape(n, 2, 2), z=z,
        layer=np.array([l.layer for l in lines], dtype=object),
        handle=np.array([l.handle for l in lines], dtype=object),
        transparent=np.array([l.transparent for l in lines], bool),
        two_sided=np.array([l.two_sided for l in lines], bool),
        meta=dict(model.meta),
    )


def dumps_map(linemap: LineMap) -> str:
    """The map as native JSON text."""
    return dump_json(map_to_dict(linemap))


def is_map_document(data) -> bool:
    """Whether parsed JSON is meant as a native map (not a segments plan)."""
    return isinstance(data, dict) and (data.get("format") == "lfcs-map"
                                       or "lines" in data and "segments" not in data)


def read_map(path) -> LineMap:
    """Read and strictly validate a native map file (``InputError`` naming the file)."""
    return map_from_data(load_json(path), path)


def map_from_data(data, path) -> LineMap:
    """Validate already parsed map JSON from ``path`` (errors name the file)."""
    if not isinstance(data, dict):
        raise InputError(path, f"expected a JSON object with 'lines', got {type(data).__name__}")
    if data.get("format") not in (None, "lfcs-map"):
        raise InputError(path, f"not an lfcs map (format {data.get('format')!r})")
    linemap = map_from_model(validate_model(MapFileModel, data, path))
    from lfcs.limits import check_extent

    check_extent(path, [linemap.start, linemap.end])
    return linemap


def write_map(linemap: LineMap, path) -> None:
    """Write a map as native JSON, atomically."""
    atomic_write_text(path, dumps_map(linemap))
