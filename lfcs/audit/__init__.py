"""Observability audit of a line map by geometry (paper 4.3 and 5).

Where in the building can an EKF with line features correct all of x, y and
theta, at a given laser height?  :func:`audit` answers per cell of the free
space: exact visibility (:mod:`.visibility`), the lines a scan would extract
and their covariances (:mod:`.observability`, Eqs. 11-18), the information
and expected one-scan posterior, the geometric test of 4.3 and a class.
:mod:`.report` turns the result into the JSON report and zones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfcs.audit.area_coverage import coverage, coverage_warning
from lfcs.audit.envelope import DEFAULT_DOOR_GAP
from lfcs.audit.distribute import audit_cells
from lfcs.audit.freespace import FreeSpace, free_space, grid_cells
from lfcs.audit.observability import CLASSES, AuditOptions, HeadingResults
from lfcs.audit.report import audit_report, cell_summary, plane_faces
from lfcs.audit.sensor import SensorModel
from lfcs.linemap import LineMap

__all__ = ["AuditResult", "audit", "AuditOptions", "SensorModel", "CLASSES", "free_space",
           "grid_cells"]


@dataclass(frozen=True)
class AuditResult:
    """One audited height.

    Attributes
    ----------
    cells : ndarray, shape (C, 2)
        Cell centres, metres.
    results : HeadingResults
        Per (cell, heading).
    per_cell : dict
        :func:`lfcs.audit.report.cell_summary` of ``results``.
    linemap : LineMap
        The faces at the audited height.
    free : FreeSpace or None
        The free space the cells came from (``None`` when cells were given).
    sensor : SensorModel
    options : AuditOptions
    resolution : float
        Metres.
    """

    cells: np.ndarray
    results: HeadingResults
    per_cell: dict
    linemap: LineMap
    free: FreeSpace | None
    sensor: SensorModel
    options: AuditOptions
    resolution: float

    @property
    def klass(self) -> np.ndarray:
        """Class code of each cell (:data:`CLASSES`), shape (C,)."""
        return self.per_cell["klass"]

    @property
    def envelope_cells(self):
        """Cells of the whole envelope's free space (same grid), shape (E, 2), or None."""
        if self.free is None or self.free.whole is None:
            return None
        return self.free.cells(self.resolution, "whole")

    @property
    def outdoor_cells(self):
        """Free cells of the faces' convex hull outdoors, left out (same grid), or None."""
        if self.free is None or self.free.outdoor is None:
            return None
        return self.free.cells(self.resolution, "outdoor")

    def report(self, *, map_info: dict | None = None, worst: int = 10) -> dict:
        """The JSON-ready report (see :func:`lfcs.audit.report.audit_report`).

        With a free space, the summary states ``audited_area_m2``,
        ``envelope_area_m2``, ``coverage`` and ``outdoor_area_m2``
        (:func:`lfcs.audit.area_coverage.coverage`) and ``warnings`` lists the
        coverage warning, if any.  ``per_cell`` is a
        :class:`lfcs.audit.report.CellColumns` of the audit's arrays, written as the
        per-cell arrays block by block (:func:`lfcs.io.results.audit_outputs.write_report`).
        """
        meta = {"map": {"lines_at_height": len(self.linemap), **(map_info or {})},
                "sensor": self.sensor.model_dump(mode="json"),
                "options": self.options.model_dump(mode="json"),
                "resolution": self.resolution,
                "free_space": self.free.source if self.free is not None else "cells"}
        report = audit_report(self.cells, self.results, meta=meta, worst=worst,
                              per_cell=self.per_cell)
        envelope_cells = self.envelope_cells
        if envelope_cells is not None:
            report["summary"].update(coverage(self.cells, envelope_cells, self.resolution,
                                              self.outdoor_cells))
        warning = coverage_warning(report["summary"])
        report["warnings"] = [warning] if warning else []
        report["faces"] = plane_faces(self.linemap)
        return report


def audit(linemap: LineMap, sensor: SensorModel = SensorModel(),
          options: AuditOptions = AuditOptions(), *, resolution: float = 0.25, cells=None,
          polygon=None, seeds=None, clearance: float = 0.25,
          door_gap: float = DEFAULT_DOOR_GAP, outdoors: bool = False, jobs: int = 1,
          scheduler: str | None = None, progress=None) -> AuditResult:
    """Audit the observability of the pose over a map's free space.

    Parameters
    ----------
    linemap : LineMap
        The whole map.  The cells are where the robot can stand: the free space
        of the faces at *every* height (a low wall is no place for a robot even
        if the laser passes over it); the visible lines are those of
        ``linemap.at_height(sensor.height)``.
    sensor : SensorModel
    options : AuditOptions
    resolution : float
        Cell pitch, metres.
    cells : array_like, shape (C, 2), optional
        Audit these positions instead of the free space.
    polygon, seeds, clearance, door_gap, outdoors
        See :func:`lfcs.audit.freespace.free_space`.
    jobs : int
        Local worker processes.
    scheduler : str, optional
        Address of a Dask scheduler to run on instead (:mod:`lfcs.parallel`).
    progress : callable, optional
        ``progress(n_cells_done)``.

    Returns
    -------
    AuditResult
    """
    plane = linemap.at_height(sensor.height)
    free = None
    if cells is None:
        free = free_space(linemap, clearance=clearance, door_gap=door_gap, polygon=polygon,
                          seeds=seeds, outdoors=outdoors)
        cells = free.cells(resolution)
    cells = np.asarray(cells, float).reshape(-1, 2)
    results = audit_cells(plane, cells, sensor, options, jobs=jobs,
                          scheduler=scheduler, progress=progress)
    return AuditResult(cells, results, cell_summary(results), plane, free, sensor, options,
                       float(resolution))
