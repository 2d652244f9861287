"""Generated floor plans at a real building's scale, for benchmarks and tests.

:func:`multiwing_floor` draws a university-like floor: wings of a given depth
around courtyards, each a double-loaded corridor between rows of rooms, with
thick outer walls (window openings glazed with one glass pane each, a
pilaster inside between two windows), partitions, one door opening per room and passages where the
corridors of two wings meet.  Walls are solids (the union of their
rectangles): one face per edge of their outline, free space on the outside.
Deterministic for a given ``seed``; metres, origin at the south-west corner
(``origin`` moves it, e.g. to test plans far from the coordinate origin).
"""

from __future__ import annotations

import numpy as np
import shapely

from lfcs.linemap import LineMap

__all__ = ["multiwing_floor"]

_OUTER, _INNER, _DOOR, _CORRIDOR = 0.35, 0.15, 1.0, 2.4   # metres
_WINDOW, _BAY, _PILASTER = 1.5, 3.6, 0.3             # window width and pitch, pilaster size


def _wing(x0, y0, x1, y1, rooms, rng):
    """Wall rectangles and window panes of a wing along x: (boxes, panes as (2, 2) arrays)."""
    boxes, panes = [], []
    ym = 0.5 * (y0 + y1)
    for ya, yb in ((y0, y0 + _OUTER), (y1 - _OUTER, y1)):
        edges = [x0]
        for xw in np.arange(x0 + _BAY / 2, x1 - _BAY / 2, _BAY):
            edges += [xw, xw + _WINDOW]
            yp = 0.5 * (ya + yb)
            panes.append(np.array([[xw, yp], [xw + _WINDOW, yp]]))
            xp = xw + (_WINDOW + _BAY) / 2 - _PILASTER / 2          # between two windows
            inner = yb if ya == y0 else ya
            side = _PILASTER if ya == y0 else -_PILASTER
            if xp + _PILASTER < x1 - _OUTER:
                boxes.append(shapely.box(xp, min(inner, inner + side), xp + _PILASTER,
                                         max(inner, inner + side)))
        edges.append(x1)
        boxes += [shapely.box(a, ya, b, yb) for a, b in zip(edges[::2], edges[1::2])]
    boxes += [shapely.box(x0, y0, x0 + _OUTER, y1), shapely.box(x1 - _OUTER, y0, x1, y1)]
    for ya, yb, yw in ((y0 + _OUTER, ym - _CORRIDOR / 2 - _INNER, ym - _CORRIDOR / 2 - _INNER),
                       (ym + _CORRIDOR / 2 + _INNER, y1 - _OUTER, ym + _CORRIDOR / 2)):
        boxes += _room_row(x0 + _OUTER, x1 - _OUTER, ya, yb, yw, rooms, rng)
    return boxes, panes


def _room_row(xa, xb, ya, yb, yw, rooms, rng):
    """Partitions between ya and yb and the corridor wall at yw, one door per room."""
    cuts = [xa]
    while cuts[-1] < xb - rooms[0] - 1e-9:
        cuts.append(min(cuts[-1] + rng.uniform(*rooms), xb))
        if xb - cuts[-1] < rooms[0]:
            cuts[-1] = xb
    boxes = [shapely.box(x - _INNER / 2, ya, x + _INNER / 2, yb) for x in cuts[1:-1]]
    edges = [xa - _OUTER]
    for a, b in zip(cuts[:-1], cuts[1:]):
        d = a + rng.uniform(0.3, b - a - _DOOR - 0.3)
        edges += [d, d + _DOOR]
    edges.append(xb + _OUTER)
    boxes += [shapely.box(a, yw, b, yw + _INNER) for a, b in zip(edges[::2], edges[1::2])]
    return boxes


def _transposed(boxes, panes):
    swap = [0, 1, 1, 0, 0, 0]
    return ([shapely.affinity.affine_transform(b, swap) for b in boxes],
            [p[:, ::-1] for p in panes])


def _wings(width, height, depth):
    """(x0, y0, x1, y1, along_x) of the wings: a ring around two courtyards and a middle wing."""
    w, h, d = width, height, depth
    return [(0, 0, w, d, True), (0, h - d, w, h, True), (0, d, d, h - d, False),
            (w - d, d, w, h - d, False), (w / 2 - d / 2, d, w / 2 + d / 2, h - d, False)]


def _passages(wings, depth):
    """Openings where a cross wing's corridor meets the wings at its ends."""
    cuts = []
    for x0, y0, x1, y1, along_x in wings:
        if not along_x:
            xm = 0.5 * (x0 + x1)
            for y in (y0, y1):
                cuts.append(shapely.box(xm - _CORRIDOR / 2, y - 1.0, xm + _CORRIDOR / 2, y + 1.0))
    return shapely.union_all(cuts)


def _solid_faces(solid) -> LineMap:
    """One face per outline edge of the solids, free space outside."""
    starts, ends = [], []
    for poly in shapely.get_parts(shapely.orient_polygons(solid)):
        for ring in (poly.exterior, *poly.interiors):
            xy = np.asarray(ring.coords)
            starts.append(xy[:-1])
            ends.append(xy[1:])
    s, e = np.concatenate(starts), np.concatenate(ends)
    d = e - s
    length = np.hypot(d[:, 0], d[:, 1])
    s, e, d, length = s[length > 1e-9], e[length > 1e-9], d[length > 1e-9], length[length > 1e-9]
    return LineMap.from_faces(s, e, np.stack([d[:, 1], -d[:, 0]], 1) / length[:, None],
                              layer=np.full(len(s), "walls"))


def _pane_faces(panes) -> LineMap:
    s = np.array([p[0] for p in panes])
    e = np.array([p[1] for p in panes])
    d = e - s
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    k = len(s)
    return LineMap.from_faces(np.r_[s, e], np.r_[e, s], np.r_[n, -n], layer=np.full(2 * k, "glass"),
                              transparent=np.ones(2 * k, bool), two_sided=np.ones(2 * k, bool))


def multiwing_floor(width: float = 168.0, height: float = 93.0, *, depth: float = 18.0,
                    rooms=(3.0, 6.0), seed: int = 0, origin=(0.0, 0.0)) -> LineMap:
    """A multi-wing floor of ``width`` x ``height`` metres (see the module notes).

    Parameters
    ----------
    width, height : float
        Footprint, metres (at least ``3 * depth`` by ``2 * depth`` plus a courtyard).
    depth : float
        Depth of a wing, metres.
    rooms : (float, float)
        Range of room widths along the corridor, metres.
    seed : int
        Seed of the room widths and door positions.
    origin : (float, float)
        Plan coordinates of the south-west corner, metres.

    Returns
    -------
    LineMap
        Wall faces (layer ``walls``, every height) and glass panes (``glass``,
        transparent, two-sided).
    """
    rng = np.random.default_rng(seed)
    wings = _wings(width, height, depth)
    boxes, panes = [], []
    for x0, y0, x1, y1, along_x in wings:
        if along_x:
            b, p = _wing(x0, y0, x1, y1, rooms, rng)
        else:
            b, p = _transposed(*_wing(y0, x0, y1, x1, rooms, rng))
        boxes += b
        panes += p
    solid = shapely.difference(shapely.union_all(boxes), _passages(wings, depth))
    plan = LineMap.concatenate([_solid_faces(solid), _pane_faces(panes)])
    shift = np.asarray(origin, float)
    return LineMap.from_faces(plan.start + shift, plan.end + shift, plan.normal,
                              layer=plan.layer, transparent=plan.transparent,
                              two_sided=plan.two_sided)
