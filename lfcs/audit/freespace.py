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
2. **Region** (:func:`lfcs.audit.envelope.building_region`, from the faces at
   every height so that it is one region for all heights): the building's
   inside (openings up to ``door_gap`` closed; outdoors left out); with
   ``outdoors`` also the outdoor floor bounded on most sides; when nothing is
   enclosed the region bounded on most sides, and when nothing is bounded the
   convex hull (:attr:`FreeSpace.source` says which).
3. ``free = region - solids - lines.buffer(clearance)``; its cells
   (:meth:`FreeSpace.cells`) leave out the points behind their nearest face
   (:func:`lfcs.mapping.regions.behind_faces`: the inside of a thick wall
   whose outline does not close, which no polygon of step 1 holds).

Instead of the region the caller may give a polygon (solids and clearance
still removed); seed points keep the connected parts of the free space that
contain one.  :attr:`FreeSpace.outdoor` is the free space of the faces' convex
hull outside the region: what an audit of the inside leaves out.  Cells are
the centres of a square grid of pitch ``resolution`` aligned on multiples of
it (so translating the map by whole cells translates the cells).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from lfcs.audit.area_coverage import grid_cells
from lfcs.audit.envelope import DEFAULT_DOOR_GAP, building_region
from lfcs.linemap import LineMap
from lfcs.mapping.regions import behind_faces, nearest_faces, outside_faces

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
        ``"inside"``, ``"envelope"`` (inside and outdoor floor), ``"bounded"``,
        ``"convex-hull"`` (see :func:`lfcs.audit.envelope.building_region`),
        ``"seeds"`` or ``"polygon"``.
    solids : shapely.Geometry
        The union of solid polygons removed from it.
    whole : shapely.Geometry
        The free space of the whole region (equal to ``geometry`` unless
        seeds or a polygon chose part of it): what coverage is measured against.
    outdoor : shapely.Geometry or None
        The free space of the faces' convex hull outside the region (left out).
    region : shapely.Geometry or None
        The building's region (:func:`lfcs.audit.envelope.building_region`)
        before solids and clearance are removed.
    faces : LineMap or None
        The faces whose backs bound wall bodies (:meth:`cells` leaves those out).
    """

    geometry: object
    source: str
    solids: object
    whole: object = None
    outdoor: object = None
    faces: LineMap | None = None
    region: object = None

    def cells(self, resolution: float, part: str = "geometry") -> np.ndarray:
        """Grid cells of ``part`` (``"geometry"``, ``"whole"`` or ``"outdoor"``) not in a wall body.

        A wall body is inside the building's region and behind its nearest
        face; the corner sliver of an inside (:func:`~lfcs.mapping.regions.outside_faces`)
        is in front of outer faces only.  Outside the region (a user's area
        reaching outdoors) nothing is dropped.

        Parameters
        ----------
        resolution : float
            Cell pitch, metres.
        part : str

        Returns
        -------
        ndarray, shape (C, 2)
            Metres, sorted by y then x.
        """
        cells = grid_cells(getattr(self, part), resolution)
        if self.faces is None or not len(cells) or part == "outdoor":
            return cells
        nearest = nearest_faces(self.faces, cells)  # one search for both tests
        body = behind_faces(self.faces, cells, nearest=nearest)
        if self.region is not None:  # a wall's body is inside the building
            inside = shapely.contains_xy(self.region, cells[:, 0], cells[:, 1])
            body &= inside
            if inside.any():
                body |= inside & outside_faces(self.faces, cells, self.region, nearest=nearest)
        return cells[~body]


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


def free_space(linemap: LineMap, *, clearance: float = 0.25,
               door_gap: float = DEFAULT_DOOR_GAP, polygon=None, seeds=None,
               outline: LineMap | None = None, outdoors: bool = False) -> FreeSpace:
    """The free space of ``linemap``'s scanning plane.

    Parameters
    ----------
    linemap : LineMap
        Faces at the audited height (``at_height`` applied).
    clearance : float
        Robot radius: cells closer than this to any face are dropped, metres.
    door_gap : float
        Widest opening closed to tell the inside from outdoors, metres.
    polygon : shapely.Geometry or array_like, shape (K, 2), optional
        The region to audit instead of the building's (minus solids and clearance).
    seeds : array_like, shape (S, 2), optional
        Points in the spaces to audit.
    outline : LineMap, optional
        The faces that bound the building (default ``linemap``); pass the map
        at every height so that the audited region is the same at every
        scanning height.
    outdoors : bool
        Also the outdoor floor bounded on most sides.

    Returns
    -------
    FreeSpace
    """
    solids = shapely.union_all(solid_polygons(linemap))
    outline = linemap if outline is None else outline
    region, source = building_region(outline, door_gap=door_gap, outdoors=outdoors)
    faces = _dilated(linemap, clearance) if len(linemap) else None  # once for every part
    whole = _minus_faces(region, faces, solids)
    outdoor = shapely.Polygon()
    if len(outline):
        hull = shapely.convex_hull(shapely.union_all(_lines(outline)))
        outdoor = shapely.difference(_minus_faces(hull, faces, solids), region)
    parts = {"solids": solids, "whole": whole, "outdoor": outdoor, "faces": linemap,
             "region": region}
    if polygon is not None:
        return FreeSpace(_minus_faces(_as_polygon(polygon), faces, solids), "polygon", **parts)
    if seeds is not None:
        return FreeSpace(_containing(whole, seeds), "seeds", **parts)
    return FreeSpace(whole, source, **parts)


def _minus_faces(region, dilated, solids):
    """``region`` minus the solids and the faces' clearance buffer ``dilated`` (None: no faces)."""
    if dilated is None:
        return region
    region = shapely.difference(region, solids)
    return shapely.difference(region, dilated)


def _as_polygon(polygon):
    if isinstance(polygon, shapely.Geometry):
        return polygon
    return shapely.Polygon(np.asarray(polygon, float).reshape(-1, 2))


