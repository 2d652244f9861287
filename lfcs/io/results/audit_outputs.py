"""Writers of the audit outputs: JSON report, GeoJSON zones, heatmap PNG.

All three are written atomically (:mod:`lfcs.io.files.atomic`).  The report's
pydantic model :class:`AuditReportModel` is published as a JSON Schema
(``lfcs schema``) and checked before writing.
"""

from __future__ import annotations

from typing import Literal, Optional

from pydantic import ConfigDict, Field

from lfcs.audit.observability import AuditOptions
from lfcs.audit.report import REPORT_SCHEMA_ID
from lfcs.audit.sensor import SensorModel
from lfcs.io.files.atomic import atomic_write_text
from lfcs.io.files.jsonfile import dump_json, write_json
from lfcs.io.results.reports import CommandLine, LfcsVersion
from lfcs.models import StrictModel

__all__ = ["AuditReportModel", "RoomModel", "FacesModel", "HeightAuditModel", "write_report",
           "write_geojson"]

ClassName = Literal["blind", "degenerate", "observable"]
Num = Optional[float]


class _Strict(StrictModel):
    model_config = ConfigDict(populate_by_name=True)


class SummaryModel(_Strict):
    """Headline numbers of one audited height."""

    cells: int = Field(ge=0, description="cells audited")
    observable_fraction: float = Field(ge=0, le=1)
    degenerate_fraction: float = Field(ge=0, le=1)
    blind_fraction: float = Field(ge=0, le=1)
    median_min_eigenvalue: Num = Field(None, description="median smallest information eigenvalue")
    median_weak_std: Num = Field(None, description="median posterior std along the weak direction, m")
    mean_lines: Num = Field(None, description="mean lines extracted per scan")
    height: float = Field(description="scanning-plane height, metres")
    lines_at_height: int = Field(0, ge=0, description="map faces in the scanning plane")
    audited_area_m2: Num = Field(None, ge=0, description="area of the audited cells, m²")
    envelope_area_m2: Num = Field(None, ge=0,
                                  description="area of the whole envelope's free cells, m²")
    coverage: Num = Field(None, ge=0, le=1,
                          description="fraction of the envelope's free cells audited")
    outside_envelope_m2: Num = Field(None, ge=0,
                                     description="audited area outside the envelope, m²")
    outdoor_area_m2: Num = Field(None, ge=0,
                                 description="free area of the plan's convex hull outdoors, "
                                             "left out of the audit, m²")


class WorstCellModel(_Strict):
    """One of the worst cells."""

    x: float
    y: float
    class_: ClassName = Field(alias="class")
    min_eigenvalue: Num
    weak_direction_deg: Num
    weak_std: Num
    n_lines: int


class PerCellModel(_Strict):
    """Per-cell arrays (all of one length), each cell at its worst heading."""

    x: list[float]
    y: list[float]
    class_: list[ClassName] = Field(alias="class")
    min_eigenvalue: list[Num]
    mean_min_eigenvalue: list[Num]
    weak_direction_deg: list[Num]
    weak_std: list[Num]
    std_x: list[Num]
    std_y: list[Num]
    std_theta: list[Num]
    n_lines: list[int]
    observable_headings: list[Num]
    eigenvalues: list[list[Num]] = Field(description="information eigenvalues, ascending")
    weakest_eigenvector: list[list[Num]] = Field(description="(x, y, theta) of the smallest")


class HeightRowModel(_Strict):
    """One height of a comparison."""

    height: float
    cells: int
    observable_fraction: float
    degenerate_fraction: float
    blind_fraction: float
    median_min_eigenvalue: Num
    lines_at_height: int = 0
    coverage: Num = None


class ComparisonModel(_Strict):
    """``--compare-heights``: the heights ranked, best first."""

    best_height: float
    reason: str
    heights: list[HeightRowModel]


class RoomModel(_Strict):
    """One room (an IFC space, or a room of a plan cut at its doors): its cells and observable
    fraction."""

    name: str
    cells: int = Field(ge=0)
    fraction: Optional[float] = Field(None, ge=0, le=1,
                                      description="observable share of its cells; null if none")


class FacesModel(_Strict):
    """The faces of the scanning plane (to draw the map under the heatmap)."""

    segments: list[tuple[float, float, float, float]] = Field(
        description="x0, y0, x1, y1 of each face, metres")
    layer: list[str] = Field(description="source layer of each face")
    transparent: list[bool] = Field(description="glass: the laser passes")


class HeightAuditModel(_Strict):
    """``--compare-heights``: the results of one other height than the report's."""

    height: float = Field(description="scanning-plane height, metres")
    summary: SummaryModel
    worst_cells: list[WorstCellModel]
    warnings: list[str] = Field(default_factory=list)
    rooms: Optional[list[RoomModel]] = None
    faces: Optional[FacesModel] = None
    per_cell: PerCellModel


class AuditReportModel(_Strict):
    """The ``lfcs audit`` JSON report (one height, plus an optional comparison).

    Version 2 added ``command``, ``lfcs_version``, ``faces`` and ``other_heights``;
    version 3 audits the building's inside (outdoors left out: ``free_space``
    ``inside``, ``summary.outdoor_area_m2``) and reports derived rooms.
    """

    schema_: Literal["urn:lfcs:schema:audit-report:3"] = Field(REPORT_SCHEMA_ID, alias="$schema")
    format: Literal["lfcs-audit"] = "lfcs-audit"
    version: Literal[3] = 3
    command: CommandLine
    lfcs_version: LfcsVersion = None
    map: dict = Field(description="source and line counts")
    sensor: SensorModel
    options: AuditOptions
    resolution: float = Field(gt=0, description="cell pitch, metres")
    free_space: str = Field(description="where the cells came from")
    summary: SummaryModel
    worst_cells: list[WorstCellModel]
    comparison: Optional[ComparisonModel] = None
    warnings: list[str] = Field(default_factory=list, description="e.g. coverage below 0.8")
    rooms: Optional[list[RoomModel]] = Field(None, description="per room, for maps with rooms")
    faces: Optional[FacesModel] = None
    other_heights: list[HeightAuditModel] = Field(
        default_factory=list, description="--compare-heights: every other height's results")
    per_cell: PerCellModel


def write_report(report: dict, path) -> None:
    """Validate the report against :class:`AuditReportModel` and write it atomically (streamed)."""
    AuditReportModel.model_validate(report)
    write_json(path, report)  # streamed: the text of a large audit is never held whole


def write_geojson(collection: dict, path) -> None:
    """Write a GeoJSON FeatureCollection atomically."""
    atomic_write_text(path, dump_json(collection))


