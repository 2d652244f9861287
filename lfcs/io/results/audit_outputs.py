"""Writers of the audit outputs: JSON report, GeoJSON zones, heatmap PNG.

All three are written atomically (:mod:`lfcs.io.files.atomic`).  The report's
pydantic model :class:`AuditReportModel` is published as a JSON Schema
(``lfcs schema``) and checked as the report is written: everything but the
per-cell arrays before writing, the per-cell arrays (kept as numpy arrays by
:class:`lfcs.audit.report.CellColumns`) one block at a time as they are
written, each against its own field's type in :class:`PerCellModel`, and each
of ``summary.cells`` values (:func:`write_report`).
"""

from __future__ import annotations

from typing import Literal, Optional

from pydantic import ConfigDict, Field, TypeAdapter, ValidationError

from lfcs.audit.observability import AuditOptions
from lfcs.audit.report import REPORT_SCHEMA_ID
from lfcs.audit.sensor import SensorModel
from lfcs.errors import LfcsError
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


#: Each per-cell array's pydantic validator: its :class:`PerCellModel` field's type, strict
#: as the model is (no NaN or infinity).
_CELL_ARRAYS = {field.alias or name: TypeAdapter(field.annotation,
                                                 config=ConfigDict(allow_inf_nan=False))
                for name, field in PerCellModel.model_fields.items()}


class _CheckedColumns:
    """Block arrays (:class:`~lfcs.audit.report.CellColumns`) that validate each block against
    its array's :data:`_CELL_ARRAYS` type as it is written, and each array's length.

    A bad block raises :class:`~lfcs.errors.LfcsError` (an lfcs fault, not the input's):
    the atomic write then leaves no file.
    """

    def __init__(self, columns, cells: int, where: str):
        if set(columns.names) != set(_CELL_ARRAYS):
            raise LfcsError(f"{where}per_cell has the arrays {sorted(columns.names)}, the report "
                            f"model {sorted(_CELL_ARRAYS)}")
        self.columns, self.cells, self.where = columns, cells, where

    def array_blocks(self):
        """The arrays of the columns, each block checked before it is handed on."""
        for name, blocks in self.columns.array_blocks():
            yield name, self._checked(name, blocks)

    def _checked(self, name, blocks):
        n = 0
        for block in blocks:
            try:
                _CELL_ARRAYS[name].validate_python(block)
            except ValidationError as err:  # the first error, at its cell's index
                first = err.errors()[0]
                index, *inner = first["loc"] or (0,)
                raise LfcsError(f"the audit report is not valid: {self.where}per_cell.{name}"
                                f"[{n + index}]{''.join(f'[{i}]' for i in inner)}: "
                                f"{first['msg']} (got {first.get('input')!r})") from None
            n += len(block)
            yield block
        if n != self.cells:
            raise LfcsError(f"the audit report is not valid: {self.where}per_cell.{name} has {n} "
                            f"values, {self.where}summary.cells {self.cells}")


#: What the model validates in place of block arrays: their arrays, empty.
_NO_CELLS = {name: [] for name in _CELL_ARRAYS}


def _split_cells(part: dict, where: str):
    """``part`` (the report, or one of its ``other_heights``) with block arrays as ``per_cell``
    for the model (empty arrays) and for the writer (checked)."""
    columns = part.get("per_cell")
    if not hasattr(columns, "array_blocks"):
        return part, part
    cells = (part.get("summary") or {}).get("cells")  # the model refuses a report without
    return ({**part, "per_cell": _NO_CELLS},
            {**part, "per_cell": _CheckedColumns(columns, cells, where)})


def write_report(report: dict, path) -> None:
    """Validate the report against :class:`AuditReportModel` and write it atomically (streamed).

    Per-cell arrays held as block arrays (:class:`~lfcs.audit.report.CellColumns`: the
    report of :meth:`lfcs.audit.AuditResult.report`) are validated block by block as they
    are written (see the module's docstring); plain lists by the model, before writing.
    """
    model, written = _split_cells(report, "")
    others = [_split_cells(o, f"other_heights[{i}].")
              for i, o in enumerate(report.get("other_heights") or ())]
    if others:
        model = {**model, "other_heights": [m for m, _ in others]}
        written = {**written, "other_heights": [w for _, w in others]}
    AuditReportModel.model_validate(model)
    write_json(path, written)  # streamed: the text of a large audit is never held whole


def write_geojson(collection: dict, path) -> None:
    """Write a GeoJSON FeatureCollection atomically."""
    atomic_write_text(path, dump_json(collection))


