"""A storey's wall figures on two definitions, to compare the map with reference sections.

The reference sections of ``../shared/data/ifc/README.md`` cut **each wall
on its own**: every wall is a closed outline (both faces and both ends), so
the total counts the ends of walls that abut other walls and the parts of
faces that another wall touches.  A map keeps only the faces that border free
space: the outline of the union of the walls.  The two totals differ by those
hidden contact faces (twice the contact length).  :func:`wall_figures` gives
both, with the map's own, so each is compared like for like:

* ``cut_length`` (README definition): the plain triangle cut of the storey's
  walls, summed wall by wall; the README's "total length".
* ``outline_length`` (map definition): the boundary of the union of the same
  cuts (:func:`lfcs.mapping.mesh_section.union_outline`, another method than
  the reader's :func:`~lfcs.mapping.mesh_section.cancel_coincident`).
* ``map_length``: the map's opaque ``IfcWall`` faces at that height.  It can
  be shorter than ``outline_length`` where another element stands against a
  wall (a counter hides the wall face behind it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfcs.mapping.mesh_section import section_triangles, union_outline

__all__ = ["WallFigures", "wall_figures"]


@dataclass(frozen=True)
class WallFigures:
    """Wall figures of one storey at one height (metres).

    Attributes
    ----------
    height : float
        Above the storey floor.
    cut_length, cut_segments : float, int
        The plain cut, wall by wall (README definition).
    outline_length : float
        Boundary of the union of the walls' cuts (faces bordering free space).
    map_length : float
        The map's opaque wall faces at ``height``.
    cut_extent, map_extent : tuple of 4 floats
        ``(xmin, ymin, xmax, ymax)`` of the cut and of the map's wall faces.
    """

    height: float
    cut_length: float
    cut_segments: int
    outline_length: float
    map_length: float
    cut_extent: tuple
    map_extent: tuple


def _length(seg) -> float:
    return float(np.hypot(*(seg[:, 1] - seg[:, 0]).T).sum()) if len(seg) else 0.0


def _extent(seg) -> tuple:
    if not len(seg):
        return (np.nan,) * 4
    pts = np.asarray(seg).reshape(-1, 2)
    return tuple(float(v) for v in (*pts.min(axis=0), *pts.max(axis=0)))


def wall_figures(cut, height: float) -> WallFigures:
    """Figures of a :class:`~lfcs.io.plans.ifc.reader.StoreyCut` at ``height`` above its floor."""
    z = cut.storey.elevation + height
    walls = [section_triangles(tri, z)[0] for layer, glass, tri in cut.meshes
             if layer == "IfcWall" and not glass]
    raw = np.concatenate(walls) if walls else np.zeros((0, 2, 2))
    plan = cut.plan
    at = (plan.z[:, 0] <= height) & (height <= plan.z[:, 1])
    faces = plan.segments[at & (plan.layer == "IfcWall") & ~plan.transparent]
    return WallFigures(float(height), _length(raw), len(raw),
                       float(union_outline(walls).boundary.length), _length(faces),
                       _extent(raw), _extent(faces))
