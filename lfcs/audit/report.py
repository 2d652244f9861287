"""The audit report as plain data: summary, worst cells, per-cell arrays, zones.

Pure functions of the audit's arrays (no files, no terminal).  Each cell is
reported at its **worst heading** (lowest class, then smallest eigenvalue);
``mean_min_eigenvalue`` and ``observable_headings`` give the mean over
headings.  The heatmap quantity ``min_eigenvalue`` is the smallest eigenvalue
of the one-scan information matrix of ``(x, y, theta)``; the **weak
direction** is the major axis of the expected posterior position covariance
(degrees in ``[0, 180)``, map frame), ``weak_std`` its standard deviation.
The per-cell arrays stay numpy arrays (:class:`CellColumns`) until they are
written, one block at a time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from lfcs.audit.observability import CLASSES, HeadingResults

__all__ = ["REPORT_SCHEMA_ID", "CELL_BLOCK", "CellColumns", "cell_summary", "summarize",
           "zones_geojson", "compare_heights", "audit_report", "plane_faces"]

REPORT_SCHEMA_ID = "urn:lfcs:schema:audit-report:3"


#: Cells per block of the report's per-cell arrays: the Python values of one
#: block of one array (a few MB) are all that is made at a time.
CELL_BLOCK = 16384

#: The report's per-cell arrays, in its order: name -> the JSON values of the
#: cells ``s`` (a slice) from the cells ``c`` (C, 2) and the summary ``p``.
_COLUMNS = {
    "x": lambda c, p, s: _list(c[s, 0]),
    "y": lambda c, p, s: _list(c[s, 1]),
    "class": lambda c, p, s: [CLASSES[k] for k in p["klass"][s]],
    "min_eigenvalue": lambda c, p, s: _list(p["min_eigenvalue"][s], 4),
    "mean_min_eigenvalue": lambda c, p, s: _list(p["mean_min_eigenvalue"][s], 4),
    "weak_direction_deg": lambda c, p, s: _list(np.degrees(p["weak_direction"][s]), 4),
    "weak_std": lambda c, p, s: _list(p["weak_std"][s], 4),
    "std_x": lambda c, p, s: _list(p["std"][s, 0], 4),
    "std_y": lambda c, p, s: _list(p["std"][s, 1], 4),
    "std_theta": lambda c, p, s: _list(p["std"][s, 2], 4),
    "n_lines": lambda c, p, s: [int(v) for v in p["n_lines"][s]],
    "eigenvalues": lambda c, p, s: [_list(row, 4) for row in p["eigenvalues"][s]],
    "weakest_eigenvector": lambda c, p, s: [_list(row, 4) for row in p["weakest_eigenvector"][s]],
    "observable_headings": lambda c, p, s: _list(p["observable_headings"][s], 4),
}


@dataclass(frozen=True, eq=False)
class CellColumns:
    """The report's ``per_cell`` arrays, kept as the audit's numpy arrays.

    The JSON values (numbers rounded to 6 significant digits for ``x``, ``y``,
    4 for the rest; ``null`` for NaN; class names; ints) are made one block of
    ``block`` cells of one array at a time (:meth:`array_blocks`), so a report
    of a million cells never holds them as Python lists for all its cells.

    Attributes
    ----------
    cells : ndarray, shape (C, 2)
        Cell centres, metres.
    per_cell : dict
        :func:`cell_summary` of the cells' results, arrays of leading shape (C,).
    block : int
        Cells per block.
    """

    cells: np.ndarray
    per_cell: dict
    block: int = CELL_BLOCK

    #: The arrays' names, in the report's order.
    names = tuple(_COLUMNS)

    def __len__(self) -> int:
        return len(self.cells)

    def array_blocks(self):
        """The arrays one after the other, each in blocks made as they are asked for.

        Yields
        ------
        name : str
        blocks : iterator of list
            The JSON values of cells ``[k * block, (k + 1) * block)`` for k = 0, 1, ...
            (numbers, ``None``, class names; ``[e0, e1, e2]`` rows for
            ``eigenvalues`` and ``weakest_eigenvector``).
        """
        for name, values in _COLUMNS.items():
            yield name, self._blocks(values)

    def _blocks(self, values):
        for start in range(0, len(self), self.block):
            yield values(self.cells, self.per_cell, slice(start, start + self.block))


def cell_summary(results: HeadingResults) -> dict:
    """Per-cell values at the worst heading, and means over headings.

    Parameters
    ----------
    results : HeadingResults
        Shapes (C, H, ...).

    Returns
    -------
    dict of ndarray, each of leading shape (C,)
        ``klass``, ``heading``, ``eigenvalues`` (C, 3, ascending),
        ``weakest_eigenvector`` (C, 3: x, y, theta), ``min_eigenvalue``,
        ``mean_min_eigenvalue``, ``weak_direction`` (radians, NaN when blind),
        ``weak_std`` (metres), ``std`` (C, 3), ``n_lines``, ``spread``,
        ``rank``, ``observable_headings``.
    """
    eig = np.linalg.eigvalsh(results.information)          # (C, H, 3)
    lam = np.maximum(eig[..., 0], 0.0)
    worst_class = results.klass.min(axis=1, keepdims=True)
    masked = np.where(results.klass == worst_class, lam, np.inf)
    h = np.argmin(masked, axis=1) if lam.size else np.zeros(0, int)
    rows = np.arange(results.klass.shape[0])
    post = results.posterior[rows, h]
    w, v = np.linalg.eigh(post[:, :2, :2])
    major = v[:, :, 1]
    direction = np.mod(np.arctan2(major[:, 1], major[:, 0]), np.pi)
    klass = results.klass[rows, h]
    _, vectors = np.linalg.eigh(results.information[rows, h])
    return {
        "klass": klass, "heading": h, "eigenvalues": np.maximum(eig[rows, h], 0.0),
        "weakest_eigenvector": vectors[:, :, 0],
        "min_eigenvalue": lam[rows, h], "mean_min_eigenvalue": lam.mean(axis=1),
        "weak_direction": np.where(klass == 0, np.nan, direction),
        "weak_std": np.sqrt(np.maximum(w[:, 1], 0.0)),
        "std": np.sqrt(np.maximum(np.diagonal(post, axis1=1, axis2=2), 0.0)),
        "n_lines": results.n_lines[rows, h], "spread": results.spread[rows, h],
        "rank": results.rank[rows, h],
        "observable_headings": (results.klass == 2).mean(axis=1),
    }


def _num(x, digits: int = 6):
    x = float(x)
    return None if not math.isfinite(x) else float(f"{x:.{digits}g}")


def _list(values, digits: int = 6):
    return [_num(v, digits) for v in np.asarray(values, float).ravel()]


def summarize(cells, per_cell: dict, *, worst: int = 10) -> dict:
    """Summary numbers and the worst cells.

    Parameters
    ----------
    cells : ndarray, shape (C, 2)
    per_cell : dict
        From :func:`cell_summary`.
    worst : int
        How many worst cells to list (smallest ``min_eigenvalue``).

    Returns
    -------
    dict
        ``{"summary": {...}, "worst_cells": [...]}``.
    """
    klass = per_cell["klass"]
    n = int(klass.size)
    frac = {name: (float(np.mean(klass == code)) if n else 0.0)
            for code, name in enumerate(CLASSES)}
    lam = per_cell["min_eigenvalue"]
    summary = {
        "cells": n,
        "observable_fraction": frac["observable"],
        "degenerate_fraction": frac["degenerate"],
        "blind_fraction": frac["blind"],
        "median_min_eigenvalue": _num(np.median(lam)) if n else None,
        "median_weak_std": _num(np.median(per_cell["weak_std"])) if n else None,
        "mean_lines": _num(np.mean(per_cell["n_lines"])) if n else None,
    }
    order = np.lexsort((lam, klass))[:worst]
    worst_cells = [{
        "x": _num(cells[i, 0]), "y": _num(cells[i, 1]), "class": CLASSES[klass[i]],
        "min_eigenvalue": _num(lam[i]), "weak_direction_deg": _num(
            np.degrees(per_cell["weak_direction"][i])), "weak_std": _num(per_cell["weak_std"][i]),
        "n_lines": int(per_cell["n_lines"][i])} for i in order]
    return {"summary": summary, "worst_cells": worst_cells}


def zones_geojson(cells, klass, resolution: float, *, properties: dict | None = None) -> dict:
    """Degenerate and blind zones as a GeoJSON FeatureCollection (union of cell squares).

    Parameters
    ----------
    cells : ndarray, shape (C, 2)
    klass : ndarray of int, shape (C,)
    resolution : float
        Cell side, metres.
    properties : dict, optional
        Added to every feature.

    Returns
    -------
    dict
        One feature per class ``degenerate`` and ``blind`` (possibly empty
        geometry), coordinates in metres of the map frame.
    """
    features = []
    half = resolution / 2.0
    for code in (1, 0):
        pts = np.asarray(cells, float)[np.asarray(klass) == code]
        boxes = shapely.box(pts[:, 0] - half, pts[:, 1] - half, pts[:, 0] + half, pts[:, 1] + half)
        zone = shapely.union_all(boxes, grid_size=resolution / 1000.0)
        features.append({"type": "Feature",
                         "properties": {"class": CLASSES[code], "cells": int(len(pts)),
                                        "area_m2": _num(len(pts) * resolution**2),
                                        **(properties or {})},
                         "geometry": shapely.geometry.mapping(zone) if len(pts)
                         else {"type": "MultiPolygon", "coordinates": []}})
    return {"type": "FeatureCollection", "features": features}


def compare_heights(summaries: dict, *, tolerance: float = 0.01) -> dict:
    """Which scanning height is best: the paper's LFCS choice, made from the plan.

    Parameters
    ----------
    summaries : dict
        ``height -> summary`` (from :func:`summarize`).
    tolerance : float
        Observable fractions within ``tolerance`` of the highest count as equal.

    Returns
    -------
    dict
        ``best_height``, ``reason`` and the per-height numbers, best first.
        Best: the highest observable fraction; among heights within
        ``tolerance`` of it, the **simplest cross-section** (fewest lines per
        scan: fewer, longer features, the LFCS of §3 -- the plan cannot show
        clutter or people, so the plane meeting less of the building is the
        safer one once the pose is observable), then the lowest blind
        fraction, then the largest median smallest eigenvalue.
    """
    top = max(s["observable_fraction"] for s in summaries.values())

    def key(item):
        h, s = item
        tied = s["observable_fraction"] >= top - tolerance
        return (not tied, -s["observable_fraction"] if not tied else 0.0,
                s.get("mean_lines", 0.0) if tied else 0.0, s["blind_fraction"],
                -(s["median_min_eigenvalue"] or 0.0), h)

    ranked = sorted(summaries.items(), key=key)
    best_h, best = ranked[0]
    reason = (f"height {best_h:g} m: {100 * best['observable_fraction']:.1f}% of "
              f"{best['cells']} cells observable")
    if len(ranked) > 1:
        h2, s2 = ranked[1]
        reason += f" (next: {h2:g} m with {100 * s2['observable_fraction']:.1f}%)"
        if s2["observable_fraction"] >= top - tolerance:
            reason += (f"; as observable, with the simpler cross-section: "
                       f"{best.get('mean_lines', 0):.1f} vs {s2.get('mean_lines', 0):.1f} lines per scan")
    return {"best_height": best_h, "reason": reason,
            "heights": [{"height": h, **{k: s[k] for k in (
                "cells", "observable_fraction", "degenerate_fraction", "blind_fraction",
                "median_min_eigenvalue", "lines_at_height", "coverage") if k in s}} for h, s in ranked]}


def audit_report(cells, results: HeadingResults, *, meta: dict, worst: int = 10,
                 per_cell: dict | None = None) -> dict:
    """The full JSON-ready report of one height.

    Parameters
    ----------
    cells : ndarray, shape (C, 2)
    results : HeadingResults
    meta : dict
        ``map``, ``sensor``, ``options``, ``resolution``, ``free_space`` entries.
    worst : int
    per_cell : dict, optional
        ``cell_summary(results)`` when the caller already has it.

    Returns
    -------
    dict
        Plain data but ``per_cell``: a :class:`CellColumns` of the audit's
        arrays, which lfcs's JSON writers (:func:`lfcs.io.files.jsonfile.write_json`)
        turn into the report's per-cell arrays block by block.
    """
    if per_cell is None:
        per_cell = cell_summary(results)
    head = summarize(cells, per_cell, worst=worst)
    head["summary"]["height"] = meta["sensor"]["height"]
    head["summary"]["lines_at_height"] = int(meta["map"].get("lines_at_height", 0))
    return {"$schema": REPORT_SCHEMA_ID, "format": "lfcs-audit", "version": 3, **meta,
            **head, "comparison": None, "per_cell": CellColumns(cells, per_cell)}


def plane_faces(linemap) -> dict:
    """The faces of the scanning plane, to draw the map under a heatmap without the map file.

    Parameters
    ----------
    linemap : LineMap
        The map at the audited height.

    Returns
    -------
    dict
        ``segments`` (N lists ``[x0, y0, x1, y1]``, metres), ``layer`` (N
        names) and ``transparent`` (N booleans).
    """
    seg = np.concatenate([linemap.start, linemap.end], axis=1) if len(linemap) else np.zeros((0, 4))
    return {"segments": [_list(row) for row in seg],
            "layer": [str(v) for v in linemap.layer],
            "transparent": [bool(v) for v in linemap.transparent]}
