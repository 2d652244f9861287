"""Rooms (named free-space polygons, e.g. IFC ``IfcSpace`` footprints) and per-room results.

A room is ``{"name": str, "polygon": [[x, y], ...]}`` (metres, plan frame),
the form kept in a map's ``meta["rooms"]``.  Pure functions: shapely and numpy.
"""

from __future__ import annotations

import numpy as np
import shapely

__all__ = ["footprint", "rooms_region", "per_room_fractions"]


def footprint(segments) -> np.ndarray | None:
    """The largest polygon closed by ``segments`` (a room's cut outline), exterior ring.

    Parameters
    ----------
    segments : array_like, shape (N, 2, 2)
        Section of a space's solid, metres.

    Returns
    -------
    ndarray, shape (K, 2) or None
        Exterior ring (closing point omitted), ``None`` when nothing closes.
    """
    seg = np.round(np.asarray(segments, float).reshape(-1, 2, 2), 6)
    if not len(seg):
        return None
    polys = shapely.get_parts(shapely.polygonize(shapely.linestrings(seg)))
    polys = [p for p in polys if p.area > 1e-6]
    if not polys:
        return None
    best = max(polys, key=lambda p: p.area)
    return np.asarray(best.exterior.coords)[:-1]


def rooms_region(rooms):
    """The union of the rooms' polygons (a shapely geometry), or ``None`` when no room."""
    polys = [shapely.Polygon(r["polygon"]) for r in rooms or () if len(r["polygon"]) >= 3]
    polys = [shapely.make_valid(p) for p in polys]
    return shapely.union_all(polys) if polys else None


def per_room_fractions(rooms, cells, klass, code: int) -> list[dict]:
    """Per room: its cells and the fraction of them whose class is ``code``.

    Parameters
    ----------
    rooms : list of dict
    cells : ndarray, shape (C, 2)
        Audited cell centres, metres.
    klass : ndarray of int, shape (C,)
    code : int
        The class counted (e.g. observable).
    """
    pts = shapely.points(np.asarray(cells, float)) if len(cells) else np.zeros(0, object)
    out = []
    for r in rooms:
        poly = shapely.make_valid(shapely.Polygon(r["polygon"]))
        inside = shapely.contains(poly, pts) if len(pts) else np.zeros(0, bool)
        n = int(np.count_nonzero(inside))
        frac = float(np.mean(np.asarray(klass)[inside] == code)) if n else None
        out.append({"name": r["name"], "cells": n, "fraction": frac})
    return out
