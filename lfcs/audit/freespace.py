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
2. **Envelope** (:mod:`lfcs.audit.envelope`, from the faces at every height
   so that it is one region for all heights): the inside of the outer walls
   (closed at ``door_gap``) united with the squares bounded by faces on more
   than half of the bearings (an open plan's podium).  When nothing is
   bounded the convex hull of the map is used, and :attr:`FreeSpace.source`
   says so.
3. ``free = envelope - solids - lines.buffer(clearance)``.

Instead of the envelope the caller may give a polygon (solids and clearance
still removed); seed points keep the connected parts of the free space that contain one.  Cells are the centres of a square grid
of pitch ``resolution`` aligned on multiples of it (so translating the map
by whole cells translates the cells).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from lfcs.audit.coverage import grid_cells
from lfcs.audit.envelope import envelope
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
        ``"envelope"``, ``"seeds"``, ``"polygon"`` or ``"convex-hull"``
        (nothing bounded: the hull of the faces).
    solids : shapely.Geometry
        The union of solid polygons removed from it.
    whole : shapely.Geometry
        The free space of the whole envelope (equal to ``geometry`` unless
        seeds or a polygon chose part of it): what coverage is measured against.
    """

    geometry: object
    source: str
    solids: object
    whole: object = None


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
        The region to audit instead of the envelope (minus solids and clearance).
    seeds : array_like, shape (S, 2), optional
        Points in the spaces to audit.
    outline : LineMap, optional
        The faces that bound the building for the envelope (default
        ``linemap``); pass the map at every height so that the audited
        region is the same at every scanning height.

    Returns
    -------
    FreeSpace
    """
    solids = shapely.union_all(solid_polygons(linemap))
    outline = linemap if outline is None else outline
    region = envelope(outline, door_gap=door_gap) if len(outline) else shapely.Polygon()
    source = "envelope"
    if shapely.is_empty(region) and len(outline):
        region = shapely.convex_hull(shapely.union_all(_lines(outline)))
        source = "convex-hull"
    whole = _minus_faces(region, linemap, solids, clearance)
    if polygon is not None:
        return FreeSpace(_minus_faces(_as_polygon(polygon), linemap, solids, clearance),
                         "polygon", solids, whole)
    if seeds is not None:
        return FreeSpace(_containing(whole, seeds), "seeds", solids, whole)
    return FreeSpace(whole, source, solids, whole)


def _minus_faces(region, linemap: LineMap, solids, clearance: float):
    """``region`` minus the solids and the faces' ``clearance`` buffer."""
    if not len(linemap):
        return region
    region = shapely.difference(region, solids)
    return shapely.difference(region, _dilated(linemap, clearance))


def _as_polygon(polygon):
    if isinstance(polygon, shapely.Geometry):
        return polygon
    return shapely.Polygon(np.asarray(polygon, float).reshape(-1, 2))


