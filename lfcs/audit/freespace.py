"""The audited cells: the building's free space, where the robot can stand.

:func:`lfcs.audit.audit` passes the faces of every height, so the cells are
the same for every scanning height (a low wall or a table is no place for the
robot even where the laser passes over it); pass ``linemap.at_height(h)`` for
the free space of one plane.  Free space is found from the map with shapely:

1. **Solids** (wall bodies, pillars, furniture outlines) are the faces of the
   planar arrangement of all lines (:func:`shapely.polygonize` of the noded
   lines) that lie on the *back* side of the faces around them: a point just
   behind the middle of each one-sided face votes "solid" for the polygon it
   falls in, a point just in front votes "free".  Faces of walls drawn as one
   line (``two_sided``) only vote "free": both their sides are free.
2. **Enclosure** ("inside the outer walls", from the faces at every height
   so that it is one region for all heights): the lines dilated by
   ``door_gap / 2`` (which closes door and window gaps up to ``door_gap``),
   with their holes filled, eroded back by as much.  When nothing is enclosed
   (an open pavilion) the convex hull of the map is used, and
   :attr:`FreeSpace.source` says so.
3. ``free = enclosed - solids - lines.buffer(clearance)``.

Instead of the enclosure the caller may give a polygon; seed points keep the
connected parts of the free space that contain one.  Cells are the centres of a square grid
of pitch ``resolution`` aligned on multiples of it (so translating the map
by whole cells translates the cells).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from lfcs.limits import LimitError, limit
from lfcs.linemap import LineMap

__all__ = ["FreeSpace", "free_space", "grid_cells", "solid_polygons"]

_VOTE_OFFSET = 1e-3  # metres


@dataclass(frozen=True)
class FreeSpace:
    """Free space of a scanning plane.

    Attributes
    ----------
    geometry : shapely.Geometry
        (Multi)polygon, metres.
    source : str
        ``"enclosed"``, ``"seeds"``, ``"polygon"`` or ``"convex-hull"``.
    solids : shapely.Geometry
        The union of solid polygons removed from it.
    """

    geometry: object
    source: str
    solids: object


def _lines(linemap: LineMap):
    return shapely.linestrings(np.stack([linemap.start, linemap.end], axis=1))


def _dilated(linemap: LineMap, radius: float):
    """Union of the lines' buffers (buffering each line first is far faster in GEOS)."""
    if radius <= 0:
        return shapely.union_all(_lines(linemap))
    return shapely.union_all(shapely.buffer(_lines(linemap), radius, quad_segs=4))


def _votes(polygons, linemap: LineMap) -> np.ndarray:
    """Free minus solid votes of the face midpoints' neighbours, per polygon."""
    mid = 0.5 * (linemap.start + linemap.end)
    free_pts = mid + _VOTE_OFFSET * linemap.normal
    solid_pts = (mid - _VOTE_OFFSET * linemap.normal)[~linemap.two_sided]
    votes = np.zeros(len(polygons))
    if not len(polygons):
        return votes
    tree = shapely.STRtree(polygons)
    for pts, sign in ((free_pts, 1.0), (solid_pts, -1.0)):
        if len(pts):
            _, poly = tree.query(shapely.points(pts), predicate="within")
            np.add.at(votes, poly, sign)
    return votes


def solid_polygons(linemap: LineMap):
    """Polygons of the arrangement lying behind their faces (wall bodies, pillars).

    Parameters
    ----------
    linemap : LineMap

    Returns
    -------
    ndarray of shapely.Polygon
    """
    if not len(linemap):
        return np.array([], dtype=object)
    noded = shapely.union_all(_lines(linemap))
    polygons = shapely.get_parts(shapely.polygonize(shapely.get_parts(noded)))
    return polygons[_votes(polygons, linemap) < 0]


def _enclosed(linemap: LineMap, door_gap: float):
    """The inside of the outer walls: the filled closing of the lines (or None)."""
    r = door_gap / 2.0
    walls = _dilated(linemap, r)
    parts = [p for p in shapely.get_parts(walls) if p.geom_type == "Polygon"]  # a 0 m door
    if not parts:                                                              # gap: lines
        return None
    filled = shapely.union_all([shapely.Polygon(part.exterior) for part in parts])
    inside = shapely.buffer(filled, -r, join_style="mitre")
    return None if shapely.is_empty(inside) or shapely.area(inside) <= 0 else inside


def _containing(region, seeds):
    """The connected parts of ``region`` that contain a seed point."""
    pts = shapely.points(np.asarray(seeds, float).reshape(-1, 2))
    parts = [p for p in shapely.get_parts(region) if shapely.intersects(p, pts).any()]
    return shapely.union_all(parts) if parts else shapely.Polygon()


def free_space(linemap: LineMap, *, clearance: float = 0.25, door_gap: float = 1.2,
               polygon=None, seeds=None, outline: LineMap | None = None) -> FreeSpace:
    """The free space of ``linemap``'s scanning plane.

    Parameters
    ----------
    linemap : LineMap
        Faces at the audited height (``at_height`` applied).
    clearance : float
        Robot radius: cells closer than this to any face are dropped, metres.
    door_gap : float
        Widest opening in the outer walls still closed for the enclosure, metres.
    polygon : shapely.Geometry or array_like, shape (K, 2), optional
        The region to audit instead of the enclosure.
    seeds : array_like, shape (S, 2), optional
        Points in the spaces to audit.
    outline : LineMap, optional
        The faces that bound the building for the enclosure (default
        ``linemap``); pass the map at every height so that the audited
        region is the same at every scanning height.

    Returns
    -------
    FreeSpace
    """
    solids = shapely.union_all(solid_polygons(linemap))
    outline = linemap if outline is None else outline
    if polygon is not None:
        region, source = _as_polygon(polygon), "polygon"
    else:
        region = _enclosed(outline, door_gap) if len(outline) else None
        source = "enclosed"
        if region is None:
            region = shapely.convex_hull(shapely.union_all(_lines(outline)))
            source = "convex-hull"
    if len(linemap):
        region = shapely.difference(region, solids)
        region = shapely.difference(region, _dilated(linemap, clearance))
    if seeds is not None and polygon is None:
        region, source = _containing(region, seeds), "seeds"
    return FreeSpace(region, source, solids)


def _as_polygon(polygon):
    if isinstance(polygon, shapely.Geometry):
        return polygon
    return shapely.Polygon(np.asarray(polygon, float).reshape(-1, 2))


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
    """
    if region is None or shapely.is_empty(region):
        return np.zeros((0, 2))
    xmin, ymin, xmax, ymax = shapely.bounds(region)
    i0, j0 = np.floor(xmin / resolution), np.floor(ymin / resolution)
    n = (np.ceil(xmax / resolution) - i0) * (np.ceil(ymax / resolution) - j0)
    if not n <= limit("audit_cells"):
        raise LimitError(None, "audit_cells", int(n) if np.isfinite(n) else n,
                         f"{xmax - xmin:.4g} x {ymax - ymin:.4g} m at {resolution:g} m; "
                         "or a coarser --resolution")
    xs = (np.arange(i0, np.ceil(xmax / resolution)) + 0.5) * resolution
    ys = (np.arange(j0, np.ceil(ymax / resolution)) + 0.5) * resolution
    xx, yy = np.meshgrid(xs, ys)
    x, y = xx.ravel(), yy.ravel()
    shapely.prepare(region)
    inside = shapely.contains_xy(region, x, y)
    return np.stack([x[inside], y[inside]], axis=1)
