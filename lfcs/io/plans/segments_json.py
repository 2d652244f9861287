"""The segments JSON plan format, for people and tools without CAD.

::

    {"units": "m",
     "segments": [{"start": [x, y], "end": [x, y], "faces": "left",
                   "layer": "walls", "z": [0, 3], "transparent": false}],
     "seeds": [[x, y]]}

Only ``start`` and ``end`` are required.  ``faces`` says on which side of
``start -> end`` free space lies: ``"left"``, ``"right"`` or ``"both"``
(default; a wall seen from both sides gives two oriented lines).  ``units``
is one of m, cm, mm, in, ft (default m) and applies to every length in the
file (coordinates, ``z``, ``seeds``).  ``z`` defaults to all heights;
``null`` leaves one end unbounded.  ``seeds`` are optional free-space points
for orientation.  Unknown keys are errors naming their JSON path.
"""

from __future__ import annotations

from typing import Annotated, Literal, Optional

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, Strict, StrictBool, model_validator

from lfcs.errors import InputError
from lfcs.io.files.jsonfile import load_json, validate_model
from lfcs.mapping.plan import Plan, PlanReadOptions

__all__ = ["UNIT_SCALE", "SEGMENTS_SCHEMA_ID", "SegmentModel", "SegmentsFileModel",
           "plan_from_model", "read_segments_json", "SegmentsJsonReader"]

#: Metres per unit of each accepted ``units`` value.
UNIT_SCALE = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}
SEGMENTS_SCHEMA_ID = "urn:lfcs:schema:segments:1"

#: A number (JSON int or float; not a string or boolean).
Number = Annotated[float, Strict()]
Vec2 = tuple[Number, Number]
Unit = Literal["m", "cm", "mm", "in", "ft"]


class SegmentModel(BaseModel):
    """One plan segment (a wall, a glass pane, a desk edge), in file units."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    start: Vec2 = Field(description="segment start [x, y]")
    end: Vec2 = Field(description="segment end [x, y]")
    faces: Literal["left", "right", "both"] = Field(
        "both", description="side(s) of start->end where free space lies")
    layer: str = Field("0", description="layer name")
    z: tuple[Optional[Number], Optional[Number]] = Field(
        (None, None), description="height interval [z_min, z_max]; null = unbounded")
    transparent: StrictBool = Field(False, description="glass: a laser may see through it")

    @model_validator(mode="after")
    def _z_ordered(self):
        lo, hi = self.z
        if lo is not None and hi is not None and lo > hi:
            raise ValueError(f"z_min {lo} is above z_max {hi}")
        return self


class SegmentsFileModel(BaseModel):
    """A segments JSON plan file."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True, allow_inf_nan=False)

    schema_: Optional[str] = Field(None, alias="$schema")
    units: Unit = Field("m", description="unit of every length in the file")
    segments: list[SegmentModel] = Field(min_length=1)
    seeds: list[Vec2] = Field(default_factory=list, description="free-space seed points [x, y]")


def _z_array(segments, scale: float) -> np.ndarray:
    lo = [(-np.inf if s.z[0] is None else s.z[0] * scale) for s in segments]
    hi = [(np.inf if s.z[1] is None else s.z[1] * scale) for s in segments]
    return np.column_stack([lo, hi]).reshape(-1, 2)


def plan_from_model(model: SegmentsFileModel, *, units: str | None = None,
                    source: str = "") -> Plan:
    """The :class:`Plan` (metres) of a validated segments file.

    Parameters
    ----------
    model : SegmentsFileModel
    units : str, optional
        Override of the file's ``units`` (``--units``).
    source : str
        File name recorded in the plan.
    """
    unit = units or model.units
    scale = UNIT_SCALE[unit]
    segs = model.segments
    coords = np.array([[s.start, s.end] for s in segs], float).reshape(-1, 2, 2) * scale
    seeds = np.array(model.seeds, float).reshape(-1, 2) * scale
    layers = np.array([s.layer for s in segs], dtype=object)
    return Plan.from_segments(
        coords, layer=layers, z=_z_array(segs, scale),
        transparent=[s.transparent for s in segs],
        faces=np.array([s.faces for s in segs], dtype=object),
        units=unit, units_source="--units" if units else ("file" if "units" in
                                                          model.model_fields_set else "default"),
        scale=scale, counts={"read": {"segment": len(segs)}, "skipped": {}},
        layers=sorted(set(layers.tolist())), seeds=seeds, source=source)


def _apply_layers(plan: Plan, options: PlanReadOptions, path) -> Plan:
    """Layer globs and the layer config: exclusions, default heights, glass, sigma; door
    symbols left out (:func:`lfcs.mapping.doors.apply_doors`).

    A segment's own ``z`` wins over the config's; ``transparent`` is the OR
    of both.
    """
    from lfcs.mapping.doors import apply_doors
    from lfcs.mapping.layers import LayerConfig, matches_any

    config = options.layer_config or LayerConfig()
    table = config.resolve(plan.layer.tolist())
    keep = np.array([table[l].include and matches_any(l, options.layers) for l in plan.layer],
                    bool)
    if not keep.any():
        raise InputError(path, f"no segments on the selected layers (available layers: "
                               f"{', '.join(plan.layers)})")
    if options.layer_config is not None:
        unbounded = np.all(np.isinf(plan.z), axis=1)
        for i, name in enumerate(plan.layer):
            s = table[name]
            if s.z is not None and unbounded[i]:
                plan.z[i] = s.z
            plan.transparent[i] |= s.transparent
            plan.sigma[i] = s.sigma
    if not keep.all():
        plan.counts = {**plan.counts, "excluded": {"segment": int((~keep).sum())}}
    doors = np.array([table[name].role == "doors" for name in plan.layer], bool).reshape(-1)
    codes = {name: k for k, name in enumerate(dict.fromkeys(plan.layer.tolist()))}
    return apply_doors(plan, np.full(len(plan), -1), doors, options.doors, keep,
                       code=[codes[name] for name in plan.layer.tolist()])


def read_segments_json(path, options: PlanReadOptions | None = None) -> Plan:
    """Read a segments JSON file into a :class:`Plan` in metres.

    Raises
    ------
    InputError
        Unreadable, not JSON, NaN/inf values, wrong types or missing fields
        (naming the JSON path and value), unknown ``--units``, or no
        segment on the selected layers (``options.layers`` globs and
        ``options.layer_config`` exclusions, case-insensitive).
    """
    options = options or PlanReadOptions()
    if options.units is not None and options.units not in UNIT_SCALE:
        raise InputError(path, f"unknown unit {options.units!r} (use one of "
                               f"{', '.join(UNIT_SCALE)})")
    data = load_json(path)
    if not isinstance(data, dict):
        raise InputError(path, f"expected a JSON object with 'segments', got "
                               f"{type(data).__name__}")
    model = validate_model(SegmentsFileModel, data, path)
    plan = plan_from_model(model, units=options.units, source=str(path))
    return _apply_layers(plan, options, path)


class SegmentsJsonReader:
    """Plan reader of the segments JSON format (:class:`~lfcs.components.PlanReader`)."""

    def __init__(self, params=None):
        self.params = params

    def read(self, path, options: PlanReadOptions) -> Plan:
        """Read ``path`` (see :func:`read_segments_json`)."""
        return read_segments_json(path, options)
