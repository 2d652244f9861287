"""The building's inside and, for open plans, the region bounded on most sides.

**Inside and outdoors** (:func:`enclosed_region`): outdoors is what a disc of
diameter ``door_gap`` (2.5 m by default) coming from beyond the plan's extent
can reach without touching a face; the inside is the rest.  So door and
window openings up to ``door_gap`` wide close the building, and the outdoor
parts of its convex hull -- the notch of an L, a court open on one side, a
band outside a facade, a podium -- stay out.  Computed as the filled
dilation of the faces by ``door_gap / 2`` (holes filled: what the disc cannot
enter), eroded back by the same radius with round joins (a morphological
closing).  At an opening the disc reaches a little way in (up to
``door_gap / 2 - sqrt((door_gap / 2)^2 - (w / 2)^2)`` past the wall line for
an opening of width ``w``: 0.1 m for a 1 m door at 2.5 m), and an outer
corner of the building keeps a sliver the disc cannot fill (under
``(1 - pi / 4) (door_gap / 2)^2`` at a right angle); enclosed parts smaller
than ``(door_gap / 2)^2`` (the slivers in the corners of free-standing walls)
are left out.

**Bounded region** (:func:`bounded_fraction`), for plans whose walls do not
close at all (a pavilion drawn as free-standing walls) and for ``outdoors``
audits: the squares of pitch ``step`` (inside the convex hull of the faces)
from whose centre faces lie (within ``reach``, by default anywhere) on *more
than* a fraction ``bound`` of all bearings.  Seen from outside a convex
building the faces span less than half of the bearings, so ``bound = 0.5``
("walls on most sides") leaves the far outside out, while a podium between
free-standing walls, the inside corner of an L and a court are kept.

:func:`building_region` chooses: the inside; the inside united with the
bounded region when outdoor space is wanted; the bounded region when nothing
is enclosed; the convex hull when nothing is bounded either.  Every face
counts, whatever its height, side or transparency: glass and a low parapet
bound the floor as much as a wall does.  Pure geometry (numpy, shapely);
:mod:`lfcs.audit.freespace` removes solids and a clearance.
"""

from __future__ import annotations

import numpy as np
import shapely

from lfcs.audit.visibility import Pieces, angular_intervals, cell_blocks
from lfcs.geometry import frozen_array
from lfcs.linemap import LineMap

__all__ = ["bounded_fraction", "bounded_mask", "enclosed_region", "envelope", "building_region",
           "DEFAULT_DOOR_GAP"]

#: Widest opening (door, window) closed to tell the inside from outdoors, metres.
DEFAULT_DOOR_GAP = 2.5

_BLOCK = 256  # cells per vectorised block
_MAX_SQUARES = 250_000  # a larger site is tested on coarser squares
_RINGS = (10.0, 30.0, 90.0)  # metres: radii of the faces tried first by bounded_mask


def _pieces(linemap: LineMap) -> Pieces:
    """Every face, both sides counting (no noding: only the angles matter)."""
    n = len(linemap)
    return Pieces(linemap.start, linemap.end, np.arange(n), linemap.rho, linemap.alpha,
                  np.zeros(n, bool))


def _union_length(lo, hi, usable) -> np.ndarray:
    """Measure of the union of angular intervals per row, radians (0 to 2 pi)."""
    hi = np.where(usable, hi, lo)
    wrap_hi = np.where(hi > np.pi, hi - 2 * np.pi, -np.pi)  # the part past +pi, moved to -pi
    lo = np.concatenate([lo, np.full_like(lo, -np.pi)], axis=1)
    hi = np.concatenate([np.minimum(hi, np.pi), wrap_hi], axis=1)
    order = np.argsort(lo, axis=1)
    lo, hi = np.take_along_axis(lo, order, 1), np.take_along_axis(hi, order, 1)
    reach = np.maximum.accumulate(hi, axis=1)
    prev = np.concatenate([np.full((lo.shape[0], 1), -np.inf), reach[:, :-1]], axis=1)
    return np.maximum(hi - np.maximum(lo, prev), 0.0).sum(axis=1)


def bounded_fraction(linemap: LineMap, points, reach: float) -> np.ndarray:
    """Fraction of bearings at which a face lies within ``reach`` of each point.

    Parameters
    ----------
    linemap : LineMap
        Faces (every height).
    points : array_like, shape (C, 2)
        Metres.
    reach : float
        Metres.

    Returns
    -------
    ndarray, shape (C,)
        In ``[0, 1]``: 1 inside a closed room, below 0.5 outside a convex
        building.
    """
    points = np.asarray(points, float).reshape(-1, 2)
    out = np.zeros(len(points))
    if not len(linemap) or not len(points):
        return out
    pieces = _pieces(linemap)
    for i in range(0, len(points), _BLOCK):
        block = points[i:i + _BLOCK]
        lo, hi, usable, _, _ = angular_intervals(block, pieces, reach, True)
        out[i:i + _BLOCK] = _union_length(lo, hi, usable) / (2 * np.pi)
    return np.clip(out, 0.0, 1.0)


def bounded_mask(linemap: LineMap, points, reach: float, bound: float) -> np.ndarray:
    """``bounded_fraction(linemap, points, reach) > bound``, faces near each point first.

    The fraction only grows with the faces counted, so a point whose faces
    within a ring of radius ``r < reach`` (:data:`_RINGS`, found by the face
    index of :func:`lfcs.audit.visibility.cell_blocks`) already exceed
    ``bound`` is decided; the others try the next ring and, last, every face
    within ``reach``.  Inside a building the first ring decides almost every
    point, so the cost per point no longer grows with the plan's lines.  The
    fractions are those of :func:`bounded_fraction`, by the compiled twin of
    its arithmetic (:func:`lfcs.kernels.envelope.covered_fraction`).

    Returns
    -------
    ndarray of bool, shape (C,)
    """
    points = np.asarray(points, float).reshape(-1, 2)
    out = np.zeros(len(points), bool)
    if not len(linemap) or not len(points):
        return out
    from lfcs.kernels.envelope import covered_fraction   # numba, on first use

    pieces, todo = _pieces(linemap), np.arange(len(points))
    cos_a, sin_a = np.cos(pieces.alpha), np.sin(pieces.alpha)
    for radius in [r for r in _RINGS if r < reach] + [reach]:
        for members, cand in cell_blocks(points[todo], pieces, radius, cells_per_block=_BLOCK):
            rows = todo[members]
            out[rows] = covered_fraction(points[rows], frozen_array(pieces.start[cand]),
                                         frozen_array(pieces.end[cand]), cos_a[cand],
                                         sin_a[cand], float(radius)) > bound
        todo = todo[~out[todo]]
        if not todo.size:
            break
    return out


def enclosed_region(linemap: LineMap, door_gap: float = DEFAULT_DOOR_GAP):
    """The building's inside: where a ``door_gap`` disc from outdoors cannot reach (or None).

    Parameters
    ----------
    linemap : LineMap
    door_gap : float
        Diameter of the disc: widest opening closed, metres.

    Returns
    -------
    shapely.Geometry or None
        (Multi)polygon, metres; ``None`` when nothing is enclosed.
    """
    if not len(linemap):
        return None
    r = door_gap / 2.0
    lines = shapely.linestrings(np.stack([linemap.start, linemap.end], axis=1))
    walls = (shapely.union_all(shapely.buffer(lines, r, quad_segs=4)) if r > 0
             else shapely.union_all(lines))
    parts = [p for p in shapely.get_parts(walls) if p.geom_type == "Polygon"]
    if not parts:  # a 0 m door gap: bare lines enclose nothing
        return None
    filled = shapely.union_all([shapely.Polygon(part.exterior) for part in parts])
    inside = shapely.buffer(filled, -r, quad_segs=4)  # round: the disc's own trace
    # a part smaller than r^2 is the sliver a disc leaves in the corner of two walls
    parts = [p for p in shapely.get_parts(inside) if shapely.area(p) >= r * r]
    return shapely.union_all(parts) if parts else None


def _bounded_region(linemap: LineMap, step: float, reach, bound: float):
    """Union of the ``step`` squares of the convex hull bounded on ``bound`` of bearings."""
    from lfcs.audit.area_coverage import grid_cells

    lines = shapely.linestrings(np.stack([linemap.start, linemap.end], axis=1))
    hull = shapely.convex_hull(shapely.union_all(lines))
    if shapely.area(hull) <= 0:
        return shapely.Polygon()
    x0, y0, x1, y1 = shapely.bounds(hull)
    step = max(step, float(np.sqrt((x1 - x0) * (y1 - y0) / _MAX_SQUARES)))  # a large site
    centres = grid_cells(hull, step)
    if reach is None:  # anywhere: the hull's diagonal
        reach = 2.0 * float(np.hypot(x1 - x0, y1 - y0)) + step
    keep = centres[bounded_mask(linemap, centres, reach, bound)]
    return _squares(keep, step)


def _squares(centres, step: float):
    """Union of the grid squares at ``centres`` (sorted by y then x), one box per row run."""
    if not len(centres):
        return shapely.Polygon()
    ij = np.round(centres / step - 0.5).astype(np.int64)
    new_run = np.r_[True, (ij[1:, 1] != ij[:-1, 1]) | (ij[1:, 0] != ij[:-1, 0] + 1)]
    first = np.flatnonzero(new_run)
    last = np.r_[first[1:] - 1, len(ij) - 1]
    h = step / 2.0
    boxes = shapely.box(centres[first, 0] - h, centres[first, 1] - h,
                        centres[last, 0] + h, centres[last, 1] + h)
    return shapely.union_all(boxes, grid_size=step / 1000.0)


def envelope(linemap: LineMap, *, door_gap: float = DEFAULT_DOOR_GAP, step: float = 0.5,
             reach: float | None = None, bound: float = 0.5):
    """The inside united with the region bounded on most sides (inside and outdoor floor).

    Parameters
    ----------
    linemap : LineMap
        The faces of every height.
    door_gap : float
        Widest gap closed for the inside, metres.
    step : float
        Pitch of the squares tested for the bounded region, metres (coarser
        when the hull's bounding box would hold more than 250,000 squares).
    reach : float, optional
        How far a face may be and still bound a square, metres (default:
        anywhere).
    bound : float
        Fraction of bearings to exceed, in ``[0, 1)``.

    Returns
    -------
    shapely.Geometry
        (Multi)polygon, metres; empty for an empty map.
    """
    if not len(linemap):
        return shapely.Polygon()
    parts = [_bounded_region(linemap, step, reach, bound)]
    enclosed = enclosed_region(linemap, door_gap)
    if enclosed is not None:
        parts.append(enclosed)
    return shapely.union_all(parts)


def building_region(linemap: LineMap, *, door_gap: float = DEFAULT_DOOR_GAP,
                    outdoors: bool = False):
    """Where the floor to audit is, and which rule gave it (see the module notes).

    Parameters
    ----------
    linemap : LineMap
        The faces of every height.
    door_gap : float
        Widest opening closed, metres.
    outdoors : bool
        Add the outdoor floor bounded on most sides (:func:`envelope`).

    Returns
    -------
    region : shapely.Geometry
        (Multi)polygon, metres; empty for an empty map.
    source : str
        ``"inside"``, ``"envelope"`` (inside and bounded outdoor floor),
        ``"bounded"`` (nothing enclosed) or ``"convex-hull"`` (nothing bounded).
    """
    if not len(linemap):
        return shapely.Polygon(), "inside"
    if outdoors:
        region, source = envelope(linemap, door_gap=door_gap), "envelope"
    else:
        region, source = enclosed_region(linemap, door_gap), "inside"
        if region is None:
            region, source = _bounded_region(linemap, 0.5, None, 0.5), "bounded"
    if shapely.is_empty(region):
        lines = shapely.linestrings(np.stack([linemap.start, linemap.end], axis=1))
        region, source = shapely.convex_hull(shapely.union_all(lines)), "convex-hull"
    return region, source
