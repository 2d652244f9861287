"""The JSON of ``lfcs layers --json``: each layer of a plan, what it holds and its role.

::

    {"$schema": "urn:lfcs:schema:lfcs-plan-layers.v1", "source": "plan.dxf",
     "units": "mm", "units_source": "$INSUNITS", "scale": 0.001,
     "layers": [{"name": "A-WALL", "role": "walls", "role_from": "name",
                 "entities": {"LINE": 120}, "blocks": {}, "door_symbols": 0,
                 "length_m": 245.3, "extent_m": [30.0, 20.0]}, ...]}

Lengths and extents in metres (after the unit).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from lfcs.mapping.roles import ROLES
from lfcs.models import StrictModel

__all__ = ["LayerRow", "LayersReport", "layers_document", "SCHEMA_URI"]

SCHEMA_URI = "urn:lfcs:schema:lfcs-plan-layers.v1"

Role = Literal[ROLES]  # type: ignore[valid-type]


class LayerRow(StrictModel):
    """One layer of the plan."""

    model_config = {"allow_inf_nan": False}

    name: str = Field(description="Layer name as in the file.")
    role: Role = Field(description="Suggested role: " + ", ".join(ROLES) + ".")
    role_from: Literal["name", "code", "geometry", "none"] = Field(
        description="What suggested it: a word of the name, a BS 1192 / ISO 13567 code, "
                    "the geometry (door blocks), or nothing (unknown).")
    entities: dict[str, int] = Field(description="Entities drawn on the layer, by type.")
    blocks: dict[str, int] = Field(description="Blocks inserted on the layer, by name.")
    door_symbols: int = Field(ge=0, description="Door symbols (swing + leaf, or door blocks).")
    length_m: float = Field(ge=0, description="Total length of the layer's lines, metres.")
    extent_m: tuple[float, float] = Field(description="Width and height of the layer's "
                                                      "lines, metres.")


class LayersReport(StrictModel):
    """Output of ``lfcs layers --json``."""

    model_config = {"populate_by_name": True, "allow_inf_nan": False}

    schema_uri: str = Field(SCHEMA_URI, alias="$schema")
    source: str = Field(description="The plan file.")
    units: str = Field(description="Unit the plan was read in.")
    units_source: str = Field(description="Where the unit came from.")
    scale: float = Field(gt=0, description="Metres per drawing unit.")
    layers: list[LayerRow]


def layers_document(path, inventory: dict) -> dict:
    """The JSON document (validated against :class:`LayersReport`)."""
    doc = {"$schema": SCHEMA_URI, "source": str(path), **inventory}
    LayersReport.model_validate(doc)
    return doc
