"""A simulated world: a line map with height intervals, unmapped clutter and people.

* the **map** (any :class:`~lfcs.linemap.LineMap` ``lfcs convert`` makes): each
  face exists between its ``z`` limits (walls full height, furniture 0-0.75 m,
  ...); transparent faces (glass) are not seen by the laser;
* **clutter**: unmapped movable boxes (chairs, boxes, trolleys) below the
  cross-section, ``density`` per 100 m² of free space, half pushed against a
  wall face and half anywhere in the free space (:func:`place_clutter`);
* **people**: :class:`~lfcs.simulation.people.Crowd`, added by the caller;
* the **free space** where people walk, clutter stands and a random route
  goes (:func:`map_free_space`): the map's rooms when it has them (the
  ``IfcSpace`` footprints of an IFC model, ``meta["rooms"]``), else the
  enclosure of its faces; or any region the caller passes.

:meth:`World.at_height` gives the opaque segments and the people's circles a
scanning plane meets; :meth:`World.clear_path` is the walkers' line of sight.
Metres throughout; every draw comes from the ``rng`` passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely

from lfcs.linemap import LineMap

__all__ = ["World", "place_clutter", "box_segments", "make_world", "map_free_space"]

#: Obstacles a walker avoids are those reaching below this height (metres).
BODY_HEIGHT = 1.5


def box_segments(center, size, angle):
    """The 4 sides ``(starts (4, 2), ends (4, 2))`` of a ``size = (w, d)`` box (metres)."""
    c, s = math.cos(angle), math.sin(angle)
    w, d = size[0] / 2, size[1] / 2
    corners = np.array([(-w, -d), (w, -d), (w, d), (-w, d)]) @ np.array([[c, s], [-s, c]])
    corners = corners + np.asarray(center, float)
    return corners, np.roll(corners, -1, axis=0)


@dataclass
class World:
    """The static part of a simulated world (map faces and clutter) and its free space.

    Attributes
    ----------
    linemap : LineMap
        The mapped faces with their height intervals.
    clutter_start, clutter_end : ndarray, shape (M, 2)
        Sides of the unmapped clutter, metres.
    clutter_top : ndarray, shape (M,)
        Height of each clutter side's object, metres (they stand on the floor).
    free : shapely.Geometry
        Where people walk and clutter stands; ``None``: :func:`map_free_space`.
    """

    linemap: LineMap
    clutter_start: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    clutter_end: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    clutter_top: np.ndarray = field(default_factory=lambda: np.zeros(0))
    free: object = None

    def __post_init__(self):
        if self.free is None:
            self.free = map_free_space(self.linemap)
        low = self.linemap.z[:, 0] < BODY_HEIGHT
        self._obs_start = np.concatenate([self.linemap.start[low], self.clutter_start])
        self._obs_end = np.concatenate([self.linemap.end[low], self.clutter_end])
        self._bounds = shapely.bounds(self.free)
        self._cache = {}

    @property
    def obstacles(self):
        """Sides people avoid ``(starts (M, 2), ends (M, 2))``: map faces reaching below
        :data:`BODY_HEIGHT` and the clutter, metres."""
        return self._obs_start, self._obs_end

    @property
    def walk(self):
        """The :class:`~lfcs.simulation.navigation.WalkGeometry` of this world (built once)."""
        if "walk" not in self._cache:
            from lfcs.simulation.navigation import walk_geometry

            self._cache["walk"] = walk_geometry(self)
        return self._cache["walk"]

    @property
    def free_area(self) -> float:
        """Free-space area, square metres."""
        return float(shapely.area(self.free))

    def with_clutter(self, starts, ends, tops) -> "World":
        """This world with extra clutter sides (same free space)."""
        return World(self.linemap, np.concatenate([self.clutter_start, starts]),
                     np.concatenate([self.clutter_end, ends]),
                     np.concatenate([self.clutter_top, tops]), self.free)

    def at_height(self, height: float):
        """Opaque segments ``(starts (S, 2), ends (S, 2))`` a plane at ``height`` metres meets
        (computed once per height, read-only contiguous arrays)."""
        key = ("at", float(height))
        if key not in self._cache:
            lm = self.linemap.at_height(height)
            lm = lm.select(~lm.transparent)
            keep = self.clutter_top >= height
            out = (np.ascontiguousarray(np.concatenate([lm.start, self.clutter_start[keep]])),
                   np.ascontiguousarray(np.concatenate([lm.end, self.clutter_end[keep]])))
            for a in out:
                a.setflags(write=False)
            self._cache[key] = out
        return self._cache[key]

    def distance_to_obstacles(self, points) -> np.ndarray:
        """Distance of each point ``(n, 2)`` to the nearest obstacle side, metres."""
        p = np.asarray(points, float).reshape(-1, 2)[:, None]
        a, b = self._obs_start[None], self._obs_end[None]
        if a.shape[1] == 0:
            return np.full(p.shape[0], np.inf)
        ab = b - a
        t = np.clip(((p - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-18), 0, 1)
        return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1).min(1)

    def clear_path(self, a, b, *, clearance: float = 0.3) -> bool:
        """True when the straight walk ``a -> b`` crosses no obstacle and ends
        ``clearance`` metres away from every obstacle."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        s, e = self._obs_start, self._obs_end
        if s.shape[0]:
            d, v = b - a, e - s
            denom = d[0] * v[:, 1] - d[1] * v[:, 0]
            w = s - a
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (w[:, 0] * v[:, 1] - w[:, 1] * v[:, 0]) / denom
                u = (w[:, 0] * d[1] - w[:, 1] * d[0]) / denom
            if np.any((np.abs(denom) > 1e-12) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)):
                return False
        return bool(self.distance_to_obstacles(b)[0] >= clearance)

    def sample_free(self, rng, count: int, *, margin: float = 0.3) -> np.ndarray:
        """``count`` uniform points of the free space at least ``margin`` metres from
        every obstacle, shape (count, 2)."""
        x0, y0, x1, y1 = self._bounds
        out = np.zeros((0, 2))
        for _ in range(1000):
            if out.shape[0] >= count:
                break
            cand = rng.uniform((x0, y0), (x1, y1), (max(4 * count, 16), 2))
            ok = shapely.contains_xy(self.free, cand[:, 0], cand[:, 1])
            cand = cand[ok]
            cand = cand[self.distance_to_obstacles(cand) >= margin]
            out = np.concatenate([out, cand])
        if out.shape[0] < count:
            raise ValueError("the free space is too small to place the requested points")
        return out[:count]


def place_clutter(world: World, density: float, rng, *, size=(0.3, 0.8), height=(0.4, 1.2)):
    """Unmapped boxes, ``density`` per 100 m² of free space: half against the nearest
    map face (aligned with it), half anywhere; each ``size`` metres a side and
    ``height`` metres tall (uniform).  Returns ``(starts, ends, tops)`` of their sides."""
    count = int(round(density * world.free_area / 100.0))
    starts, ends, tops = [np.zeros((0, 2))], [np.zeros((0, 2))], [np.zeros(0)]
    if count == 0:
        return starts[0], ends[0], tops[0]
    centers = world.sample_free(rng, count, margin=0.45)
    lm = world.linemap.at_height(0.3)
    for i, c in enumerate(centers):
        w, d = rng.uniform(*size, 2)
        angle = rng.uniform(-math.pi, math.pi)
        if i % 2 == 0 and len(lm):
            c, angle = _against_wall(lm, c, d)
        s, e = box_segments(c, (w, d), angle)
        starts.append(s)
        ends.append(e)
        tops.append(np.full(4, rng.uniform(*height)))
    return np.concatenate(starts), np.concatenate(ends), np.concatenate(tops)


def _against_wall(lm: LineMap, center, depth):
    """Move ``center`` to ``depth/2 + 5 cm`` in front of the nearest face, aligned with it."""
    a, b = lm.start, lm.end
    ab = b - a
    t = np.clip(((center - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-18), 0.05, 0.95)
    foot = a + t[:, None] * ab
    k = int(np.argmin(np.linalg.norm(center - foot, axis=1)))
    c = foot[k] + lm.normal[k] * (depth / 2 + 0.05)
    return c, math.atan2(ab[k, 1], ab[k, 0])


def map_free_space(linemap: LineMap, rooms=None):
    """Where people walk in ``linemap``: its rooms, else the enclosure of its faces.

    Parameters
    ----------
    linemap : LineMap
    rooms : list of dict, optional
        Named room polygons (``{"name", "polygon"}``, metres); default the
        map's ``meta["rooms"]`` (an IFC model's ``IfcSpace`` footprints).

    Returns
    -------
    shapely.Geometry
        The union of the rooms, or without rooms the enclosure of the faces
        (door gaps up to 2.5 m closed), minus the solids at 1 m and 5 cm.
    """
    from lfcs.audit.freespace import free_space
    from lfcs.mapping.rooms import rooms_region

    body = linemap.at_height(1.0)
    region = rooms_region(linemap.meta.get("rooms") if rooms is None else rooms)
    if region is not None:
        return free_space(body, clearance=0.05, polygon=region).geometry
    return free_space(body, clearance=0.05, door_gap=2.5, outline=linemap).geometry


def make_world(linemap: LineMap, *, clutter: float = 0.0, rng=None, free=None) -> World:
    """A :class:`World` of ``linemap`` with ``clutter`` unmapped boxes per 100 m².

    ``free``: the walkable region (a shapely geometry, metres); default
    :func:`map_free_space` (the map's rooms when it has them).
    """
    world = World(linemap, free=free)
    if clutter > 0:
        world = world.with_clutter(*place_clutter(world, clutter, rng))
    return world
