"""Writers of the audit outputs: JSON report, GeoJSON zones, heatmap PNG.

All three are written atomically (:mod:`lfcs.io.atomic`).  The report's
pydantic model :class:`AuditReportModel` is published as a JSON Schema
(``lfcs schema``) and checked before writing.
"""

from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from pydantic import ConfigDict, Field

from lfcs.audit.observability import AuditOptions
from lfcs.audit.report import REPORT_SCHEMA_ID
from lfcs.audit.sensor import SensorModel
from lfcs.io.atomic import atomic_outputs, atomic_write_text
from lfcs.io.jsonfile import dump_json
from lfcs.models import StrictModel

__all__ = ["AuditReportModel", "write_report", "write_geojson", "write_heatmap"]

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


class ComparisonModel(_Strict):
    """``--compare-heights``: the heights ranked, best first."""

    best_height: float
    reason: str
    heights: list[HeightRowModel]


class AuditReportModel(_Strict):
    """The ``lfcs audit`` JSON report (one height, plus an optional comparison)."""

    schema_: Literal["urn:lfcs:schema:audit-report:1"] = Field(REPORT_SCHEMA_ID, alias="$schema")
    format: Literal["lfcs-audit"] = "lfcs-audit"
    version: Literal[1] = 1
    map: dict = Field(description="source and line counts")
    sensor: SensorModel
    options: AuditOptions
    resolution: float = Field(gt=0, description="cell pitch, metres")
    free_space: str = Field(description="where the cells came from")
    summary: SummaryModel
    worst_cells: list[WorstCellModel]
    comparison: Optional[ComparisonModel] = None
    per_cell: PerCellModel


def write_report(report: dict, path) -> None:
    """Validate the report against :class:`AuditReportModel` and write it atomically."""
    AuditReportModel.model_validate(report)
    atomic_write_text(path, dump_json(report))


def write_geojson(collection: dict, path) -> None:
    """Write a GeoJSON FeatureCollection atomically."""
    atomic_write_text(path, dump_json(collection))


def _cell_image(cells, values, resolution):
    """Cells on their grid as an image (NaN outside) and its extent."""
    ij = np.round(cells / resolution - 0.5).astype(np.int64)
    lo = ij.min(axis=0)
    shape = tuple((ij.max(axis=0) - lo + 1)[::-1])
    image = np.full(shape, np.nan)
    image[ij[:, 1] - lo[1], ij[:, 0] - lo[0]] = values
    x0, y0 = lo * resolution
    extent = (x0, x0 + shape[1] * resolution, y0, y0 + shape[0] * resolution)
    return image, extent


def _ticks(cells, direction, resolution, max_ticks: int = 2500):
    """Short segments along the weak direction on a thinned subset of cells."""
    ok = np.isfinite(direction)
    pts, ang = cells[ok], direction[ok]
    if len(pts) > max_ticks:
        stride = math.ceil(math.sqrt(len(pts) / max_ticks))
        ij = np.round(pts / resolution - 0.5).astype(np.int64)
        keep = (ij[:, 0] % stride == 0) & (ij[:, 1] % stride == 0)
        pts, ang = pts[keep], ang[keep]
        resolution *= stride
    half = 0.4 * resolution * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    return np.stack([pts - half, pts + half], axis=1)


def _draw_cells(fig, ax, cells, min_eigenvalue, weak_direction, klass, resolution, floor,
                line_collection):
    """The eigenvalue image and the weak-direction ticks; returns the image extent."""
    image, extent = _cell_image(cells, np.log10(np.maximum(min_eigenvalue, floor)), resolution)
    shown = ax.imshow(image, origin="lower", extent=extent, cmap="magma",
                      interpolation="nearest")
    fig.colorbar(shown, ax=ax, label="log10 smallest eigenvalue of the information")
    degenerate = np.where(np.asarray(klass) == 1, weak_direction, np.nan)
    ticks = _ticks(cells, degenerate, resolution)
    if len(ticks):
        ax.add_collection(line_collection(ticks, colors="cyan", linewidths=0.8,
                                          label="weak direction (degenerate)"))
    return extent


def write_heatmap(path, cells, min_eigenvalue, weak_direction, klass, resolution: float,
                  linemap=None, *, title: str = "", floor: float = 1.0) -> None:
    """Heatmap PNG of log10 of the smallest information eigenvalue, map on top.

    Parameters
    ----------
    path : path-like
    cells : ndarray, shape (C, 2)
    min_eigenvalue : ndarray, shape (C,)
    weak_direction : ndarray, shape (C,)
        Radians (NaN: no tick).  Ticks are drawn on degenerate cells.
    klass : ndarray of int, shape (C,)
    resolution : float
        Metres.
    linemap : LineMap, optional
        Drawn with :func:`lfcs.io.figures.draw_map`.
    title : str
    floor : float
        Eigenvalues below it are shown at it (log scale).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    cells = np.asarray(cells, float).reshape(-1, 2)
    fig, ax = plt.subplots(figsize=(10, 7), dpi=120)
    extent = None
    try:
        if len(cells):
            extent = _draw_cells(fig, ax, cells, min_eigenvalue, weak_direction, klass,
                                 resolution, floor, LineCollection)
        if linemap is not None and len(linemap):
            from lfcs.io.figures import draw_map

            draw_map(ax, linemap, normals=False)
            if extent is not None:
                x0, y0, x1, y1 = linemap.extents()
                pad = 2 * resolution
                ax.set_xlim(min(x0, extent[0]) - pad, max(x1, extent[1]) + pad)
                ax.set_ylim(min(y0, extent[2]) - pad, max(y1, extent[3]) + pad)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(title)
        with atomic_outputs(path) as (tmp,):
            fig.savefig(tmp, format="png")
    finally:
        plt.close(fig)
