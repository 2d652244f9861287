"""How much of the building an audit covered: audited area, envelope area, coverage.

An audit that silently covers part of a building misleads whoever signs off
a deployment, so the report states it.  Both areas are counted on the same
grid of cells (pitch ``resolution``, :func:`grid_cells`, the one cell grid of the audit):
``envelope_area_m2`` is the free space of the whole envelope
(:attr:`lfcs.audit.freespace.FreeSpace.whole`), ``audited_area_m2`` the cells
audited, and ``coverage`` the fraction of the envelope's cells audited (cells
of a user's area outside the envelope count in the audited area, not in the
coverage).

The size of an audit is bounded before it runs: :func:`check_cell_count`
(the ``audit_cells`` limit, on bounds alone) and :func:`check_audit_memory`
(the ``audit_memory`` limit, on the measured memory per cell and heading).
"""

from __future__ import annotations

import numpy as np
import shapely

from lfcs.limits import LimitError, limit

__all__ = ["COVERAGE_WARNING", "coverage", "coverage_warning", "unaudited_cells", "grid_cells",
           "check_cell_count", "audit_memory_mb", "check_audit_memory"]

COVERAGE_WARNING = 0.8  # below this fraction the report warns
#: Peak memory of ``lfcs audit`` (measured, docs/bad-input.md,
#: ``benchmarks/bench_audit_memory.py``): the process, per audited cell and per heading of
#: a cell, in MB, KB and KB (the results and per-cell summary as numpy arrays; the report's
#: per-cell arrays and its text are written to the file block by block).
MEMORY_BASE_MB, MEMORY_CELL_KB, MEMORY_HEADING_KB = 100.0, 0.45, 0.32


def _keys(cells, resolution: float) -> np.ndarray:
    ij = np.round(np.asarray(cells, float).reshape(-1, 2) / resolution - 0.5).astype(np.int64)
    return ij[:, 0] * (1 << 32) + ij[:, 1]


def unaudited_cells(cells, envelope_cells, resolution: float) -> np.ndarray:
    """The envelope's cells that were not audited.

    Parameters
    ----------
    cells, envelope_cells : array_like, shape (C, 2) and (E, 2)
        Cell centres on the same grid, metres.
    resolution : float
        Metres.

    Returns
    -------
    ndarray, shape (U, 2)
    """
    envelope_cells = np.asarray(envelope_cells, float).reshape(-1, 2)
    missed = ~np.isin(_keys(envelope_cells, resolution), _keys(cells, resolution))
    return envelope_cells[missed]


def coverage(cells, envelope_cells, resolution: float, outdoor_cells=None) -> dict:
    """The coverage numbers of the report's summary.

    Parameters
    ----------
    cells, envelope_cells : array_like, shape (C, 2) and (E, 2)
        Audited cells and the envelope's free cells (same grid), metres.
    resolution : float
        Metres.
    outdoor_cells : array_like, shape (O, 2), optional
        The free cells outdoors (of the faces' convex hull), left out.

    Returns
    -------
    dict
        ``audited_area_m2``, ``envelope_area_m2`` (square metres),
        ``coverage`` (in ``[0, 1]``; 1.0 for an empty envelope) and
        ``outside_envelope_m2`` (audited cells outside the envelope's free
        space: a user's area reaching out of the building); with
        ``outdoor_cells``, ``outdoor_area_m2`` (their area).
    """
    n_env = len(np.asarray(envelope_cells).reshape(-1, 2))
    n_cells = len(np.asarray(cells).reshape(-1, 2))
    missed = len(unaudited_cells(cells, envelope_cells, resolution))
    cell_area = resolution**2
    out = {"audited_area_m2": float(f"{n_cells * cell_area:.6g}"),
           "envelope_area_m2": float(f"{n_env * cell_area:.6g}"),
           "coverage": (n_env - missed) / n_env if n_env else 1.0,
           "outside_envelope_m2": float(f"{(n_cells - n_env + missed) * cell_area:.6g}")}
    if outdoor_cells is not None:
        n_out = len(np.asarray(outdoor_cells).reshape(-1, 2))
        out["outdoor_area_m2"] = float(f"{n_out * cell_area:.6g}")
    return out


def coverage_warning(summary: dict) -> str | None:
    """The warning line when the coverage is below :data:`COVERAGE_WARNING`, else None."""
    c = summary.get("coverage")
    if c is None or c >= COVERAGE_WARNING:
        return None
    outside = summary.get("outside_envelope_m2") or 0.0
    return (f"only {100 * c:.1f} % of the building's free space is audited "
            f"({summary['audited_area_m2']:g} of {summary['envelope_area_m2']:g} m²"
            + (f"; {outside:g} m² audited lie outside it)" if outside > 0 else ")"))


def check_cell_count(bounds, resolution: float, path=None) -> None:
    """Refuse a grid over ``bounds`` of more cells than the ``audit_cells`` limit.

    Cheap (no geometry): run it on the map's or the area's bounds before the
    free space is worked out, so that a plan in the wrong unit is refused at
    once.

    Parameters
    ----------
    bounds : tuple of float
        ``(x_min, y_min, x_max, y_max)``, metres.
    resolution : float
        Metres.
    path : str or Path, optional
        The file, for the message.

    Raises
    ------
    LimitError
    """
    xmin, ymin, xmax, ymax = (float(b) for b in bounds)
    n = ((np.ceil(xmax / resolution) - np.floor(xmin / resolution))
         * (np.ceil(ymax / resolution) - np.floor(ymin / resolution)))
    if not n <= limit("audit_cells"):
        raise LimitError(path, "audit_cells", int(n) if np.isfinite(n) else n,
                         f"{xmax - xmin:.4g} x {ymax - ymin:.4g} m at {resolution:g} m; "
                         "or a coarser --resolution")


def audit_memory_mb(n_cells: int, n_headings: int = 1) -> float:
    """Estimated peak memory of auditing ``n_cells`` (all heights) at ``n_headings``, MB."""
    return MEMORY_BASE_MB + n_cells * (MEMORY_CELL_KB + MEMORY_HEADING_KB * n_headings) / 1000.0


def check_audit_memory(n_cells: int, n_headings: int = 1, path=None) -> None:
    """Refuse an audit estimated to need more memory than the ``audit_memory`` limit.

    Raises
    ------
    LimitError
    """
    mb = audit_memory_mb(n_cells, n_headings)
    if mb > limit("audit_memory"):
        raise LimitError(path, "audit_memory", int(round(mb)),
                         f"{n_cells:,} cells at {n_headings} heading(s); a coarser --resolution, "
                         "fewer --headings or --compare-heights, or an --area")


def grid_cells(region, resolution: float) -> np.ndarray:
    """Centres of the grid cells (pitch ``resolution``) inside ``region``.

    Parameters
    ----------
    region : shapely.Geometry
    resolution : float
        Metres.

    Returns
    -------
    ndarray, shape (C, 2)
        Sorted by y then x, metres.

    Raises
    ------
    LimitError
        The region's bounding box holds more cells than the ``audit_cells`` limit.
    """
    if region is None or shapely.is_empty(region):
        return np.zeros((0, 2))
    xmin, ymin, xmax, ymax = shapely.bounds(region)
    check_cell_count((xmin, ymin, xmax, ymax), resolution)
    i0, j0 = np.floor(xmin / resolution), np.floor(ymin / resolution)
    xs = (np.arange(i0, np.ceil(xmax / resolution)) + 0.5) * resolution
    ys = (np.arange(j0, np.ceil(ymax / resolution)) + 0.5) * resolution
    xx, yy = np.meshgrid(xs, ys)
    x, y = xx.ravel(), yy.ravel()
    shapely.prepare(region)
    inside = shapely.contains_xy(region, x, y)
    return np.stack([x[inside], y[inside]], axis=1)
