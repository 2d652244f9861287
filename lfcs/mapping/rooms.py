"""Rooms (named free-space polygons, e.g. IFC ``IfcSpace`` footprints) and per-room results.

A room is ``{"name": str, "polygon": [[x, y], ...]}`` (metres, plan frame),
the form kept in a map's ``meta["rooms"]``.  Plans without spaces (DXF,
segments) get theirs from geometry (:func:`derive_rooms`): the free space is
cut at every opening up to ``room_gap`` wide (the faces dilated by
``room_gap / 2``: door gaps close), each part that is left is a room's core,
grown back (mitred) by the same radius within the free space; a room is
named from the text labels inside it (``meta["labels"]``, the plan's
TEXT/MTEXT), area and number labels (``60 m2``) left out.  Furniture (solids
that do not stand at the rooms' height: desks, tables) does not cut rooms: its
footprint belongs to the room around it, so a label drawn over a desk names
that room.  Pure functions: shapely and numpy.
"""

from __future__ import annotations

import re

import numpy as np
import shapely

__all__ = ["footprint", "rooms_region", "per_room_fractions", "derive_rooms", "room_name",
           "DEFAULT_ROOM_GAP"]

#: Widest door closed to tell rooms apart, metres.
DEFAULT_ROOM_GAP = 1.0
#: Smallest room core kept (the room shrunk by ``room_gap / 2``), square metres.
MIN_CORE_AREA = 0.1
#: Smallest room kept (less is a gap between walls, no room), square metres.
MIN_ROOM_AREA = 1.0
#: A label that only gives an area or a number ("60 m2", "12,5 m²", "101") names no room.
_NOT_A_NAME = re.compile(r"^[\s\d.,:+-]*(m2|m²|sq\.? ?m|sqm|ft2|ft²|sq\.? ?ft|sf)?[\s.]*$",
                         re.IGNORECASE)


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


def room_name(labels) -> str | None:
    """The name of a room from the label texts inside it (reading order), or None.

    Parameters
    ----------
    labels : list of dict
        ``{"text": str, "at": [x, y]}`` (metres); a text's lines that give only
        an area or a number are left out.
    """
    texts = []
    for lab in sorted(labels, key=lambda lab: (-lab["at"][1], lab["at"][0])):
        lines = [" ".join(line.split()) for line in str(lab["text"]).split("\n")]
        text = " ".join(line for line in lines if line and not _NOT_A_NAME.match(line))
        if text:
            texts.append(text)
    seen = list(dict.fromkeys(texts))
    return " / ".join(seen) if seen else None


def derive_rooms(free, walls, labels=(), *, room_gap: float = DEFAULT_ROOM_GAP,
                 furniture=None) -> list[dict]:
    """Rooms of a free-space region cut at its doors, named from labels (see the module notes).

    Parameters
    ----------
    free : shapely.Geometry
        The free space (the building's inside minus solids), metres.
    walls : ndarray, shape (N, 2, 2)
        The faces that part rooms, metres.
    labels : list of dict
        ``{"text": str, "at": [x, y]}``, metres.
    room_gap : float
        Widest opening closed between two rooms, metres.
    furniture : shapely.Geometry, optional
        Footprints of furniture (solids left out of ``free`` that part no
        rooms): they are taken back into the space the rooms are cut from, so
        a room holds its desks and a label whose centre lies on one names it.

    Returns
    -------
    list of dict
        ``{"name", "polygon"}``, largest first, each of at least
        :data:`MIN_ROOM_AREA`; unnamed rooms are ``room 1``,
        ``room 2``, ... in reading order (top to bottom, left to right).
    """
    if free is None or shapely.is_empty(free):
        return []
    if furniture is not None and not shapely.is_empty(furniture):
        free = shapely.union(free, furniture)
    r = room_gap / 2.0
    lines = shapely.linestrings(np.asarray(walls, float).reshape(-1, 2, 2))
    cut = shapely.union_all(shapely.buffer(lines, r, quad_segs=4)) if len(lines) else None
    cores = shapely.get_parts(free if cut is None else shapely.difference(free, cut))
    cores = sorted((c for c in cores if c.area >= MIN_CORE_AREA), key=lambda c: -c.area)
    taken, polygons = shapely.Polygon(), []
    for core in cores:
        grown = shapely.difference(shapely.intersection(
            shapely.buffer(core, r, join_style="mitre"), free), taken)
        part = max(shapely.get_parts(grown), key=lambda g: g.area, default=None)
        if part is None or part.geom_type != "Polygon" or part.area < MIN_ROOM_AREA:
            continue
        polygons.append(part)
        taken = shapely.union_all([taken, part])
    return _named(polygons, list(labels))


def _named(polygons, labels) -> list[dict]:
    """Rooms ``{"name", "polygon"}`` of the polygons, named from the labels inside each."""
    at = np.array([lab["at"] for lab in labels], float).reshape(-1, 2)
    names = []
    for poly in polygons:
        inside = shapely.contains_xy(poly, at[:, 0], at[:, 1]) if len(at) else []
        names.append(room_name([lab for lab, hit in zip(labels, inside) if hit]))
    spot = [p.representative_point() for p in polygons]
    unnamed = sorted((k for k, n in enumerate(names) if n is None),
                     key=lambda k: (-spot[k].y, spot[k].x))
    for number, k in enumerate(unnamed, 1):
        names[k] = f"room {number}"
    return [{"name": n, "polygon": np.asarray(p.exterior.coords)[:-1].round(6).tolist()}
            for n, p in zip(names, polygons)]
