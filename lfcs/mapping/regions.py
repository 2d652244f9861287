"""Regions of a plan's outlines: noding, polygonizing, locating points (pure).

The geometric machinery of :mod:`lfcs.mapping.orientation`, on pieces
noded by :func:`lfcs.mapping.topology.split_segments`:

* :func:`polygon_regions` polygonizes exactly noded pieces (shapely) into the
  faces of the planar arrangement;
* :func:`classify_regions` tells free regions from thin and small solids;
* :func:`region_sides` gives the region on each side of each piece, from
  the rings the piece lies on (a dangling piece: the region holding it);
* :func:`locate_points` finds the region holding each point;
* :func:`behind_faces` tells the points inside the bodies faces bound
  (behind their nearest face), :func:`outside_faces` those in front of outer
  faces only; both can share one search of the nearest faces
  (:func:`nearest_faces`, the costly part on a large plan).
"""

from __future__ import annotations

import numpy as np

from lfcs.mapping.topology import vertex_ids

__all__ = ["polygon_regions", "classify_regions", "region_sides", "locate_points",
           "behind_faces", "outside_faces", "nearest_faces", "FREE", "SEEDED", "THIN", "SMALL",
           "DEFAULT_MAX_WALL_THICKNESS", "DEFAULT_MAX_SOLID_AREA"]

#: Default largest inscribed-circle diameter of a solid region, metres.
DEFAULT_MAX_WALL_THICKNESS = 0.8
#: Default largest area of a small solid (column, desk), square metres.
DEFAULT_MAX_SOLID_AREA = 1.5
#: Region kinds: free, free because of a seed, thin solid, small solid.
FREE, SEEDED, THIN, SMALL = 0, 1, 2, 3




def classify_regions(regions, seeds, *, max_wall_thickness=DEFAULT_MAX_WALL_THICKNESS,
                     max_solid_area=DEFAULT_MAX_SOLID_AREA):
    """Kind of each polygon region: free, seeded (free by a seed), thin or small solid.

    Parameters
    ----------
    regions : ndarray of shapely.Polygon, shape (R,)
    seeds : ndarray, shape (S, 2)
        Free-space points, metres.
    max_wall_thickness : float
        Regions whose largest inscribed circle is at most this wide are thin
        solids, metres.
    max_solid_area : float
        Regions of at most this area are small solids, square metres.

    Returns
    -------
    ndarray of int, shape (R,)
        0 free, 1 seeded, 2 thin solid, 3 small solid.
    """
    import shapely

    area = shapely.area(regions)
    kind = np.where(area <= max_solid_area, SMALL, FREE)
    # the inscribed diameter is at least 2 A / P: only narrow candidates need erosion
    candidate = (kind == FREE) & (2 * area / np.maximum(shapely.length(regions), 1e-300)
                                   <= max_wall_thickness)
    if candidate.any():
        eroded = shapely.buffer(regions[candidate], -0.5 * max_wall_thickness, quad_segs=2)
        kind[np.flatnonzero(candidate)[shapely.is_empty(eroded)]] = THIN
    holder = locate_points(regions, seeds)
    seeded = np.unique(holder[holder >= 0])
    kind[seeded[kind[seeded] != FREE]] = SEEDED
    return kind


def polygon_regions(pieces, ids=None):
    """Polygon regions of exactly noded pieces, shape (R,) of shapely Polygons.

    ``ids`` (M, 2), optional: vertex ids of the piece ends (equal exactly
    when the points are equal), computed when not given.
    """
    import shapely

    if not len(pieces):
        return np.zeros(0, dtype=object)
    if ids is None:
        ids = vertex_ids(pieces.reshape(-1, 2))[0].reshape(-1, 2)
    alive = np.ones(len(pieces), bool)
    size = int(ids.max()) + 1
    for _ in range(3):  # drop dangling chains' ends: they bound no region (speed only)
        degree = np.bincount(ids[alive].ravel(), minlength=size)
        dead = alive & ((degree[ids[:, 0]] <= 1) | (degree[ids[:, 1]] <= 1))
        if not dead.any():
            break
        alive &= ~dead
    return np.asarray(shapely.get_parts(shapely.polygonize(_chain_lines(pieces[alive], ids[alive]))),
                      dtype=object)


def _chain_lines(pieces, ids):
    """Linestrings of the chains of pieces joined at degree-2 vertices.

    The same noded edge graph (so the same polygons) as one linestring per
    piece, with far fewer, longer linestrings.  Half-edge ``2e`` runs along
    piece ``e``, ``2e + 1`` against it; each half-edge's successor through a
    degree-2 vertex is found, then every half-edge's chain end and distance
    to it by pointer jumping (until the half-edges not yet at a chain end
    stop becoming fewer: then only those on closed loops are left).  Each chain is kept in the direction whose last
    half-edge has the lower index; pieces on closed loops of degree-2
    vertices stay single.
    """
    import shapely

    n = len(pieces)
    if not n:
        return np.zeros(0, dtype=object)
    h = np.arange(2 * n)
    src = ids.ravel()  # start vertex of half-edge h: 2e -> ids[e, 0], 2e + 1 -> ids[e, 1]
    low, high = np.full(int(src.max()) + 1, 2 * n), np.full(int(src.max()) + 1, -1)
    np.minimum.at(low, src, h)
    np.maximum.at(high, src, h)
    two = np.flatnonzero(np.bincount(src) == 2)  # the two half-edges leaving each such vertex
    nxt = np.full(2 * n, -1)
    nxt[low[two] ^ 1], nxt[high[two] ^ 1] = high[two], low[two]
    last = np.where(nxt < 0, h, nxt)
    steps = (nxt >= 0).astype(np.int64)
    loop = nxt[last] >= 0
    unfinished = int(np.count_nonzero(loop))
    while unfinished:  # until only closed loops are left unfinished (their count stays)
        steps = steps + steps[last]
        last = last[last]
        loop = nxt[last] >= 0
        unfinished, before = int(np.count_nonzero(loop)), unfinished
        if unfinished == before:
            break
    kept = np.flatnonzero(~loop & (last < last[h ^ 1]))
    singles = shapely.linestrings(pieces[loop[::2]])
    if not len(kept):
        return singles
    chain_of = np.full(2 * n, -1)
    ends = kept[steps[kept] == 0]
    chain_of[ends] = np.arange(len(ends))
    chain = chain_of[last[kept]]
    length = np.bincount(chain, minlength=len(ends))
    begin = np.cumsum(length + 1) - length  # slot of each chain's first tail point
    slot = begin[chain] + length[chain] - 1 - steps[kept]
    points = np.concatenate([pieces[:, 0], pieces[:, 1]]).reshape(2, n, 2)
    coords = np.empty((len(kept) + len(ends), 2))
    coords[slot] = points[1 - (kept & 1), kept >> 1]  # each chain: its head, then every tail
    heads = kept[steps[kept] == length[chain] - 1]
    coords[begin[chain_of[last[heads]]] - 1] = points[heads & 1, heads >> 1]
    index = np.repeat(np.arange(len(ends)), length + 1)
    return np.concatenate([shapely.linestrings(coords, indices=index), singles])


def locate_points(regions, points):
    """Index of the region holding each point, ``-1`` outside all.

    Parameters
    ----------
    regions : ndarray of shapely.Polygon, shape (R,)
        Disjoint polygons.
    points : ndarray, shape (P, 2)
        Metres.

    Returns
    -------
    ndarray of int, shape (P,)
    """
    import shapely

    points = np.asarray(points, float).reshape(-1, 2)
    out = np.full(len(points), -1)
    if not len(regions) or not len(points):
        return out
    point, region = _bounds_candidates(regions, points)
    shapely.prepare(regions)  # one point-in-polygon test of all pairs; holes, boundaries: outside
    inside = shapely.contains_xy(regions[region], points[point, 0], points[point, 1])
    out[point[inside]] = region[inside]
    return out


#: Most (point, region) pairs per point and region from the x-slab search
#: before :func:`_bounds_candidates` switches to an STRtree query.
_MAX_SLAB_PAIRS = 8


def _bounds_candidates(regions, points):
    """(point, region) index pairs with the point in the region's bounds.

    Points sorted by x and one binary search per region give each region's
    x-slab (no point geometries); when the slabs hold more than
    ``_MAX_SLAB_PAIRS`` pairs per point and region (long regions over many
    points) an STRtree query on point geometries is used instead.
    """
    import shapely

    order = np.argsort(points[:, 0], kind="stable")
    xs = points[order, 0]
    bounds = shapely.bounds(regions)
    first = np.searchsorted(xs, bounds[:, 0], "left")
    count = np.maximum(np.searchsorted(xs, bounds[:, 2], "right") - first, 0)
    total = int(count.sum())
    if total > _MAX_SLAB_PAIRS * (len(points) + len(regions)):
        return shapely.STRtree(regions).query(shapely.points(points))
    region = np.repeat(np.arange(len(regions)), count)
    point = order[np.repeat(first - (np.cumsum(count) - count), count) + np.arange(total)]
    y = points[point, 1]
    near = (y >= bounds[region, 1]) & (y <= bounds[region, 3])
    return point[near], region[near]


def _ring_edges(regions):
    """Edges ``(a, b)`` of every ring of the regions and the region on their left.

    Returns a (E, 2), b (E, 2), region_left (E,) and region_right (E,), -1 where
    the ring's region is on the other side.
    """
    import shapely

    n_holes = shapely.get_num_interior_rings(regions)
    owner_hole = np.repeat(np.arange(len(regions)), n_holes)
    k = np.arange(n_holes.sum()) - np.repeat(np.cumsum(n_holes) - n_holes, n_holes)
    rings = np.concatenate([shapely.get_exterior_ring(regions),
                            shapely.get_interior_ring(regions[owner_hole], k)])
    owner = np.concatenate([np.arange(len(regions)), owner_hole])
    inside_left = shapely.is_ccw(rings) != np.r_[np.zeros(len(regions), bool),
                                                np.ones(len(owner_hole), bool)]
    coords, ring = shapely.get_coordinates(rings, return_index=True)
    same = ring[1:] == ring[:-1]
    er = ring[1:][same]
    return (coords[:-1][same], coords[1:][same], np.where(inside_left[er], owner[er], -1),
            np.where(inside_left[er], -1, owner[er]))


def _ring_vertex_ids(pieces, a, b, vertices):
    """Vertex ids of piece ends ``p, q`` and ring-edge ends ``ea, eb``.

    With ``vertices = (ids (M, 2), unique (U, 2))`` (piece-end ids in a table
    of distinct points sorted as by :func:`lfcs.mapping.topology.vertex_ids`) the ring
    points are looked up by binary search; ring points on no piece get ids
    of their own (``>= U``).
    """
    n = len(pieces)
    if vertices is None:
        ids = vertex_ids(np.concatenate([pieces[:, 0], pieces[:, 1], a, b]))[0]
        return np.split(ids, np.cumsum([n, n, len(a)]))
    piece_ids, unique = vertices
    table = np.ascontiguousarray(unique, dtype=float).view(np.complex128).ravel()
    ring = np.ascontiguousarray(np.concatenate([a, b]), dtype=float).view(np.complex128).ravel()
    at = np.minimum(np.searchsorted(table, ring), len(table) - 1)
    found = table[at] == ring
    ring_ids = np.where(found, at, len(table) + np.arange(len(ring)))
    return piece_ids[:, 0], piece_ids[:, 1], ring_ids[:len(a)], ring_ids[len(a):]


def region_sides(pieces, regions, vertices=None):
    """Region (``-1``: exterior) left and right of each piece.

    A piece on a region's ring takes the sides from the ring (its orientation
    tells which side the region is on); a piece on no ring (a dangling line)
    lies inside one region, found by its midpoint.  ``vertices``, optional:
    ``(ids (M, 2), unique (U, 2))`` of the piece ends from
    :func:`lfcs.mapping.topology.vertex_ids` (of these or of more points).
    """
    n = len(pieces)
    left, right = np.full(n, -1), np.full(n, -1)
    on_ring = np.zeros(n, bool)
    if len(regions):
        a, b, reg_l, reg_r = _ring_edges(regions)
        p, q, ea, eb = _ring_vertex_ids(pieces, a, b, vertices)
        span = int(max(p.max(initial=0), q.max(initial=0), ea.max(initial=0),
                       eb.max(initial=0))) + 1
        edge_key = np.minimum(ea, eb) * span + np.maximum(ea, eb)
        flip = ea > eb  # ring edge against the canonical (low id -> high id) direction
        can_l, can_r = np.where(flip, reg_r, reg_l), np.where(flip, reg_l, reg_r)
        order = np.argsort(edge_key, kind="stable")
        keys = edge_key[order]
        piece_key = np.minimum(p, q) * span + np.maximum(p, q)
        lo = np.searchsorted(keys, piece_key, "left")
        hi = np.searchsorted(keys, piece_key, "right")
        on_ring = hi > lo
        for k in (0, 1):  # an edge is on at most two rings
            hit = lo + k < hi
            e = order[lo[hit] + k]
            pl, pr = can_l[e], can_r[e]
            rev = p[hit] > q[hit]
            pl, pr = np.where(rev, pr, pl), np.where(rev, pl, pr)
            left[hit] = np.where(pl >= 0, pl, left[hit])
            right[hit] = np.where(pr >= 0, pr, right[hit])
    dangling = np.flatnonzero(~on_ring)
    where = locate_points(regions, pieces[dangling].mean(axis=1))
    left[dangling] = right[dangling] = where
    return left, right


def behind_faces(linemap, points, *, tolerance: float = 1e-9, nearest=None) -> np.ndarray:
    """Whether each point lies behind its nearest face: inside a wall's body.

    Free space is on the normal side of every face, so a point whose nearest
    face is one-sided and points away from it is in the body the face bounds:
    the interior of a thick wall, a pillar, a glass pane.  When the nearest
    point is a face's end it tells only where faces join there (a corner of
    the body: behind the face's line); a free end (a wall ending at a
    doorway) tells nothing.  A point equally near several faces is behind only
    when it is behind all of them; two-sided faces (single-line walls) have
    no back.

    Parameters
    ----------
    linemap : LineMap
        Faces (``start``, ``end``, ``normal``, ``two_sided``), metres.
    points : array_like, shape (P, 2)
        Metres.
    tolerance : float
        Distance behind a face's line that still counts as on it, metres.
    nearest : tuple, optional
        ``nearest_faces(linemap, points)``, when already computed.

    Returns
    -------
    ndarray of bool, shape (P,)
    """
    point, face, side, told, n = nearest_faces(linemap, points) if nearest is None else nearest
    return _all_of(point, (~linemap.two_sided[face]) & (side < -tolerance) & told, n)


def outside_faces(linemap, points, region, *, offset: float = 0.01,
                  nearest=None) -> np.ndarray:
    """Whether each point sees only outer faces as its nearest: outdoors, though in ``region``.

    A face is outer when the point ``offset`` in front of its middle is not in
    ``region`` (the building's inside): its front is outdoors.  A point of the
    region whose nearest faces seen from the front are all outer lies outside
    the building's walls: the sliver a closing disc leaves at an outer corner.

    Parameters
    ----------
    linemap : LineMap
    points : array_like, shape (P, 2)
        Metres.
    region : shapely.Geometry or callable
        The building's inside, metres, or ``region(x, y) -> bool array``.
    offset : float
        Metres.
    nearest : tuple, optional
        ``nearest_faces(linemap, points)``, when already computed.

    Returns
    -------
    ndarray of bool, shape (P,)
    """
    import shapely

    point, face, side, _, n = nearest_faces(linemap, points) if nearest is None else nearest
    front = 0.5 * (linemap.start + linemap.end) + offset * linemap.normal
    contains = region if callable(region) else lambda x, y: shapely.contains_xy(region, x, y)
    outer = ~np.asarray(contains(front[:, 0], front[:, 1]), bool) if len(linemap) else \
        np.zeros(0, bool)
    seen = side > 0                       # false without a face seen from the front
    return _all_of(point[seen], outer[face[seen]], n)


def nearest_faces(linemap, points):
    """Every (point, nearest face) pair: indices, signed distance, whether the face tells.

    ``told`` is false where the nearest point is a free end of the face (see
    :func:`behind_faces`); returns ``(point, face, side, told, n_points)``, to
    pass as ``nearest`` to :func:`behind_faces` and :func:`outside_faces` on
    the same points (each point's answer depends on its own pairs only).
    """
    import shapely

    points = np.asarray(points, float).reshape(-1, 2)
    if not len(linemap) or not len(points):
        empty = np.zeros(0, np.int64)
        return empty, empty, np.zeros(0), np.zeros(0, bool), len(points)
    tree = shapely.STRtree(shapely.linestrings(np.stack([linemap.start, linemap.end], axis=1)))
    point, face = tree.query_nearest(shapely.points(points), all_matches=True)
    a, d = linemap.start[face], linemap.end[face] - linemap.start[face]
    rel = points[point] - a
    t = np.einsum("ij,ij->i", rel, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    side = np.einsum("ij,ij->i", rel, linemap.normal[face])
    joined = _end_degrees(linemap) >= 2  # (F, 2): start, end joined to another face
    told = ((t > 0) & (t < 1)) | ((t <= 0) & joined[face, 0]) | ((t >= 1) & joined[face, 1])
    return point, face, side, told, len(points)


def _all_of(point, value, n: int) -> np.ndarray:
    """Per point (of ``n``), whether ``value`` holds for all its pairs (false without pairs)."""
    some = np.zeros(n, bool)
    some[point] = True
    failed = np.zeros(n, bool)
    np.logical_or.at(failed, point[~value], True)
    return some & ~failed


def _end_degrees(linemap) -> np.ndarray:
    """How many face ends coincide with each face's start and end, shape (F, 2)."""
    ends = np.concatenate([linemap.start, linemap.end])
    ids = vertex_ids(ends)[0]
    return np.bincount(ids)[ids].reshape(2, -1).T
