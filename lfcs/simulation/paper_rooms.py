"""The paper's simulated worlds (§6.3, Fig. 7; §6.1).

:func:`paper_room`: a square room whose walls (0-3 m) are all a laser sees in
the LFCS, with an *inner contour* of objects close to the walls below it
(boxes 0-1 m tall, 0.2-0.5 m from the wall, separated by gaps) that a laser
at a lower height sees and that the "not LFCS" map contains.
:func:`paper_corridor`: a straight corridor, walls only, or with door jambs, hanging signs
and open doorways on offices as options.  Metres.
"""

from __future__ import annotations

import numpy as np

from lfcs.geometry import segment_normals
from lfcs.linemap import LineMap
from lfcs.simulation.simple import polygon_faces

__all__ = ["WALL_HEIGHT", "CONTOUR_HEIGHT", "DOORWAY", "paper_room", "paper_corridor"]

WALL_HEIGHT, CONTOUR_HEIGHT = 3.0, 1.0


def _contour_boxes(size: float, rng):
    """Boxes ``(x0, y0, x1, y1)`` along the four walls of a ``size`` room."""
    boxes = []
    for side in range(4):
        u = rng.uniform(0.3, 1.0)
        while True:
            length, depth = rng.uniform(0.8, 2.5), rng.uniform(0.4, 0.8)
            if u + length > size - 1.5:
                break
            off = rng.uniform(0.2, 0.5)
            a, b = (u, off), (u + length, off + depth)      # along the bottom wall
            boxes.append(_rotate_box(a, b, side, size))
            u += length + rng.uniform(0.4, 1.5)
    return boxes


def _rotate_box(a, b, side, size):
    """The box ``a-b`` placed along the bottom wall, turned to wall ``side`` (0..3)."""
    pts = np.array([a, b], float)
    for _ in range(side):
        pts = np.stack([size - pts[:, 1], pts[:, 0]], -1)
    lo, hi = pts.min(0), pts.max(0)
    return (*lo, *hi)


def paper_room(size: float, rng) -> LineMap:
    """A ``size`` x ``size`` room (metres) with the inner contour of Fig. 7.

    Faces carry their height intervals: walls ``[0, 3]``, contour objects
    ``[0, 1]`` (``at_height(2.0)`` is the LFCS map, ``at_height(0.5)`` the
    not-LFCS one); map covariance zero (the world is the map).
    """
    parts = [(polygon_faces([(0, 0), (size, 0), (size, size), (0, size)]), (0.0, WALL_HEIGHT))]
    for x0, y0, x1, y1 in _contour_boxes(size, rng):
        box = polygon_faces([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], inward=False)
        parts.append((box, (0.0, CONTOUR_HEIGHT)))
    return _faces(parts, f"paper room {size:g} m")


def paper_corridor(length: float = 30.0, width: float = 2.5, *, door_frames: float = 0.0,
                   signs: float = 0.0, doorways: float = 0.0, rng=None) -> LineMap:
    """A closed corridor ``[0, length] x [0, width]`` (metres), walls 0-3 m.

    A real corridor's top view is not two perfect walls: ``door_frames`` per 10 m of each
    wall adds door jambs (0.1 m boxes standing 0.1 m out, 0-2.2 m, in pairs 1 m apart),
    ``signs`` per 10 m of corridor adds hanging signs and ceiling fixtures (0.6 x 0.05 m
    boxes across the corridor from one wall, 1.9-2.4 m), ``doorways`` per 10 m of each wall
    opens the wall on an empty office behind it (:data:`DOORWAY`: a lintel from 2.1 m up,
    so every view of §6.1 sees through) -- ``rng`` places them.  With doorways the map's
    ``meta["rooms"]`` is the corridor: people walk in it only, as many as without.
    """
    corners = [(0, 0), (length, 0), (length, width), (0, width)]
    rooms = None
    if doorways:
        offices = _doorway_offices(length, doorways, rng)
        parts = _opened_walls(length, width, offices)
        rooms = [{"name": "corridor", "polygon": [list(map(float, c)) for c in corners]}]
    else:
        parts = [(polygon_faces(corners), (0.0, WALL_HEIGHT))]
    for x0, y0, x1, y1, z in _corridor_fixtures(length, width, door_frames, signs, rng):
        box = polygon_faces([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], inward=False)
        parts.append((box, z))
    return _faces(parts, f"paper corridor {length:g} x {width:g} m", rooms)


#: A doorway of :func:`paper_corridor`: the opening's width and lintel height, the depth
#: and (largest) width of the office behind it, metres.
DOORWAY = {"width": 0.9, "lintel": 2.1, "room_depth": 3.0, "room_width": 3.0}


def _doorway_offices(length, doorways, rng):
    """Per long wall (y = 0, y = width): offices ``(x0, x1)`` (metres), one in each of
    ``round(doorways * length / 10)`` equal bays, at random in its bay; ``ValueError`` when
    a bay is narrower than a doorway and 0.3 m."""
    n = int(round(doorways * length / 10.0))
    bay = length / max(n, 1)
    room = min(DOORWAY["room_width"], bay - 0.2)
    if n == 0:
        return [[], []]
    if room < DOORWAY["width"] + 0.1:
        raise ValueError(f"{doorways:g} doorways per 10 m do not fit: a bay of {bay:.2f} m")
    out = []
    for _ in range(2):
        x0 = np.arange(n) * bay + 0.1 + rng.uniform(0.0, bay - 0.2 - room, n)
        out.append([(float(a), float(a + room)) for a in x0])
    return out


def _opened_walls(length, width, offices):
    """Faces and heights of a corridor whose long walls open on ``offices``: wall pieces
    between the doorways, a lintel over each, an office's three walls behind it."""
    centre, half = (length / 2, width / 2), DOORWAY["width"] / 2
    parts = [_facing([(0, 0, 0, width), (length, 0, length, width)], centre, (0.0, WALL_HEIGHT))]
    for y, side, rooms in ((0.0, -1.0, offices[0]), (width, 1.0, offices[1])):
        doors = [((a + b) / 2 - half, (a + b) / 2 + half) for a, b in rooms]
        cuts = [0.0] + [v for d in doors for v in d] + [length]
        parts.append(_facing([(a, y, b, y) for a, b in zip(cuts[::2], cuts[1::2])], centre,
                             (0.0, WALL_HEIGHT)))
        parts.append(_facing([(a, y, b, y) for a, b in doors], centre,
                             (DOORWAY["lintel"], WALL_HEIGHT)))
        far = y + side * DOORWAY["room_depth"]
        for a, b in rooms:
            parts.append(_facing([(a, y, a, far), (a, far, b, far), (b, far, b, y)],
                                 ((a + b) / 2, (y + far) / 2), (0.0, WALL_HEIGHT)))
    return parts


def _facing(segments, toward, z):
    """``((start, end, normal), z)`` of ``segments`` ``(x0, y0, x1, y1)`` (metres) with
    their normals turned toward the point ``toward`` (the free space they bound)."""
    s = np.asarray(segments, float).reshape(-1, 4)
    start, end = s[:, :2], s[:, 2:]
    normal = segment_normals(start, end)
    away = np.einsum("ij,ij->i", normal, np.asarray(toward, float) - (start + end) / 2) < 0
    normal[away] *= -1.0
    return (start, end, normal), z


def _corridor_fixtures(length, width, door_frames, signs, rng):
    """Boxes ``(x0, y0, x1, y1, (z0, z1))`` of :func:`paper_corridor`'s fixtures."""
    out = []
    n_doors = int(round(door_frames * length / 10.0))
    for y0, y1 in ((0.0, 0.1), (width - 0.1, width)):
        for x in (rng.uniform(1.0, length - 2.0, n_doors) if n_doors else ()):
            out += [(x, y0, x + 0.1, y1, (0.0, 2.2)), (x + 1.1, y0, x + 1.2, y1, (0.0, 2.2))]
    for x in (rng.uniform(1.0, length - 1.0, int(round(signs * length / 10.0))) if signs else ()):
        y0 = 0.0 if rng.uniform() < 0.5 else width - 0.6
        out.append((x, y0, x + 0.05, y0 + 0.6, (1.9, 2.4)))
    return out


def _faces(parts, name, rooms=None) -> LineMap:
    start = np.concatenate([p[0][0] for p in parts])
    end = np.concatenate([p[0][1] for p in parts])
    normal = np.concatenate([p[0][2] for p in parts])
    z = np.concatenate([np.tile(p[1], (p[0][0].shape[0], 1)) for p in parts])
    cov = np.zeros((start.shape[0], 2, 2))
    return LineMap.from_faces(start, end, normal, covariance=cov, z=z,
                              meta={"source": f"simulated {name}",
                                    **({"rooms": rooms} if rooms else {})})
