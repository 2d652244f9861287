"""Where people may walk: the arrays the compiled crowd step needs.

:func:`walk_geometry` turns a :class:`~lfcs.simulation.world.World` into a
:class:`WalkGeometry`: the obstacle sides people avoid (map faces reaching
below :data:`~lfcs.simulation.world.BODY_HEIGHT` and the clutter), a bucket
grid listing, per square cell, every side that comes within ``reach`` metres
of it (so the exact distance of a point to the obstacles near it is found
from its own cell), the edges of the free-space polygon (point-in-polygon by
crossings) and the **entrances** where people enter and leave.

Entrances: points ``margin`` metres inside the free space, every
``spacing`` metres along its boundary.  Where the free-space boundary runs
far from any obstacle (a door gap the envelope closed, an open map's hull)
those are the doors and only they are entrances; a closed room has no such
gap, and then the whole boundary is (people come in along the walls, as
through doors the plan does not show).  Metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

__all__ = ["WalkGeometry", "walk_geometry", "entrance_points"]

#: A free-space boundary point farther than this from every obstacle is a door gap (m).
DOOR_DISTANCE = 0.3


@dataclass(frozen=True)
class WalkGeometry:
    """Arrays of the walkable space (metres).

    Attributes
    ----------
    obs_start, obs_end : ndarray, shape (M, 2)
        Obstacle sides.
    grid : ndarray, shape (5,)
        ``(x0, y0, cell, nx, ny)`` of the bucket grid.
    cell_start : ndarray, shape (nx * ny + 1,)
        CSR offsets into ``cell_items`` (cell ``ix * ny + iy``).
    cell_items : ndarray, shape (K,)
        Obstacle indices per cell.
    reach : float
        Every side within ``reach`` of a cell is listed in it.
    poly_start, poly_end : ndarray, shape (E, 2)
        Edges of the free-space polygon(s), holes included.
    bounds : ndarray, shape (4,)
        ``(x0, y0, x1, y1)`` of the free space.
    field : ndarray, shape (fx, fy)
        Distance of each fine cell centre to the obstacles, capped at ``reach``.
    fgrid : ndarray, shape (5,)
        ``(x0, y0, cell, fx, fy)`` of the fine grid (cells of 5 cm or more).
    entrances : ndarray, shape (Q, 2)
        Where people enter and leave.
    doors : bool
        The entrances are door gaps (else the whole boundary).
    """

    obs_start: np.ndarray
    obs_end: np.ndarray
    grid: np.ndarray
    cell_start: np.ndarray
    cell_items: np.ndarray
    reach: float
    poly_start: np.ndarray
    poly_end: np.ndarray
    bounds: np.ndarray
    field: np.ndarray
    fgrid: np.ndarray
    entrances: np.ndarray
    doors: bool

    @property
    def kernel_args(self) -> tuple:
        """The ``geo`` tuple of :mod:`lfcs.kernels.crowd`."""
        return (self.obs_start, self.obs_end, self.grid, self.cell_start, self.cell_items,
                self.reach, self.poly_start, self.poly_end, self.bounds, self.field, self.fgrid)


def _buckets(starts, ends, bounds, reach: float, max_cells: int = 250_000):
    x0, y0 = bounds[0] - reach, bounds[1] - reach
    w, h = bounds[2] - bounds[0] + 2 * reach, bounds[3] - bounds[1] + 2 * reach
    cell = max(reach, float(np.sqrt(w * h / max_cells)))
    nx, ny = int(np.ceil(w / cell)) + 1, int(np.ceil(h / cell)) + 1
    lists = [[] for _ in range(nx * ny)]
    lo = np.floor((np.minimum(starts, ends) - (x0, y0) - reach) / cell).astype(int)
    hi = np.floor((np.maximum(starts, ends) - (x0, y0) + reach) / cell).astype(int)
    lo, hi = np.clip(lo, 0, (nx - 1, ny - 1)), np.clip(hi, 0, (nx - 1, ny - 1))
    for k in range(starts.shape[0]):
        for ix in range(lo[k, 0], hi[k, 0] + 1):
            for iy in range(lo[k, 1], hi[k, 1] + 1):
                lists[ix * ny + iy].append(k)
    offsets = np.zeros(nx * ny + 1, np.int64)
    offsets[1:] = np.cumsum([len(c) for c in lists])
    items = np.array([k for c in lists for k in c], np.int64)
    return np.array([x0, y0, cell, nx, ny], float), offsets, items


def _polygon_edges(geometry):
    starts, ends = [np.zeros((0, 2))], [np.zeros((0, 2))]
    for poly in shapely.get_parts(geometry):
        if shapely.get_type_id(poly) != 3:       # polygons only
            continue
        holes = [shapely.get_interior_ring(poly, k)
                 for k in range(shapely.get_num_interior_rings(poly))]
        for ring in [shapely.get_exterior_ring(poly), *holes]:
            xy = shapely.get_coordinates(ring)
            starts.append(xy[:-1])
            ends.append(xy[1:])
    return np.concatenate(starts), np.concatenate(ends)


def entrance_points(world, *, margin: float = 0.4, spacing: float = 0.5):
    """Entrances ``(Q, 2)`` of ``world`` and whether they are door gaps (module docstring)."""
    inner = shapely.buffer(world.free, -(margin + 0.05))
    points = []
    for ring in shapely.get_parts(shapely.boundary(inner)):
        length = shapely.length(ring)
        points.append(shapely.get_coordinates(
            shapely.line_interpolate_point(ring, np.arange(0.0, length, spacing))))
    pts = np.concatenate(points or [np.zeros((0, 2))]).reshape(-1, 2)
    pts = pts[world.distance_to_obstacles(pts) >= margin]
    if pts.shape[0] == 0:
        return pts, False
    border = shapely.get_coordinates(shapely.shortest_line(
        shapely.boundary(world.free), shapely.points(pts)))[0::2]
    door = world.distance_to_obstacles(border) > DOOR_DISTANCE
    return (pts[door], True) if door.any() else (pts, False)


def walk_geometry(world, *, reach: float = 1.0) -> WalkGeometry:
    """The :class:`WalkGeometry` of ``world`` (obstacles, buckets, free polygon, entrances)."""
    s, e = world.obstacles
    bounds = np.asarray(shapely.bounds(world.free), float)
    if s.shape[0]:
        lo, hi = np.minimum(s, e).min(0), np.maximum(s, e).max(0)
        bounds = np.r_[np.minimum(bounds[:2], lo), np.maximum(bounds[2:], hi)]
    grid, offsets, items = _buckets(s, e, bounds, reach)
    ps, pe = _polygon_edges(world.free)
    entrances, doors = entrance_points(world)
    f = np.ascontiguousarray
    s, e = f(s, dtype=float), f(e, dtype=float)
    field, fgrid = _field(s, e, grid, reach)
    return WalkGeometry(s, e, grid, offsets, items, float(reach), f(ps), f(pe),
                        np.asarray(shapely.bounds(world.free), float), field, fgrid,
                        f(entrances), doors)


def _field(s, e, grid, reach, max_cells: int = 4_000_000):
    from lfcs.kernels.crowd import distance_field

    w, h = grid[2] * grid[3], grid[2] * grid[4]
    cell = max(0.05, float(np.sqrt(w * h / max_cells)))
    fgrid = np.array([grid[0], grid[1], cell, np.ceil(w / cell), np.ceil(h / cell)])
    return distance_field(s, e, fgrid, float(reach)), fgrid
