"""Topology of plan segments: vertex table, noding, category codes (pure, numpy).

The layer under the conversion chain: :mod:`lfcs.mapping.cleanup`,
:mod:`lfcs.mapping.regions` and :mod:`lfcs.mapping.orientation` all build on
it and it imports none of them, so the way is one-directional
(plan -> clean -> regions -> orient -> LineMap).

* :func:`vertex_ids` -- the table of distinct points and each point's id;
* :func:`near_pairs` / :func:`snap_endpoints` -- points within a distance on a
  hashed grid, and endpoints snapped to their cluster's mean;
* :func:`candidate_pairs` / :func:`split_segments` -- segments whose boxes
  overlap, and exact noding (pieces split where others cross or touch them,
  shared endpoints made identical);
* :func:`category_codes` -- integer codes of labels (layers, faces).
"""

from __future__ import annotations

import numpy as np

__all__ = ["vertex_ids", "near_pairs", "snap_endpoints", "candidate_pairs", "split_segments",
           "category_codes", "SWEEP_CANDIDATES_PER_SEGMENT"]

#: Most x-sweep candidates per segment before :func:`candidate_pairs` uses an STRtree.
SWEEP_CANDIDATES_PER_SEGMENT = 128
#: Candidate pairs tested at once by the sweep (bounded temporaries stay in cache).
_SWEEP_CHUNK = 1 << 15

_STENCIL = ((0, 0), (0, 1), (1, -1), (1, 0), (1, 1))



def _components(n, pairs_a, pairs_b):
    """Connected-component labels (smallest member) of ``n`` nodes and edges."""
    labels = np.arange(n)
    if not len(pairs_a):
        return labels
    while True:  # min-label propagation with pointer jumping
        new = labels.copy()
        np.minimum.at(new, pairs_a, labels[pairs_b])
        np.minimum.at(new, pairs_b, labels[pairs_a])
        new = new[new]
        if np.array_equal(new, labels):
            return labels
        labels = new


def vertex_ids(points):
    """Id per point, equal exactly when the coordinates are equal (one sort).

    Parameters
    ----------
    points : ndarray, shape (P, 2)

    Returns
    -------
    ids : ndarray of int, shape (P,)
        Ids ``0 .. U-1`` in lexicographic order of the coordinates.
    unique : ndarray, shape (U, 2)
        The distinct points, ``unique[ids] == points``.
    """
    points = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
    if not len(points):
        return np.zeros(0, np.int64), np.zeros((0, 2))
    # complex numbers sort by real, then imaginary part: a lexsort in one pass
    order = np.argsort(points.view(np.complex128).ravel(), kind="stable")
    ordered = points[order]
    new = np.ones(len(points), bool)
    new[1:] = (ordered[1:, 0] != ordered[:-1, 0]) | (ordered[1:, 1] != ordered[:-1, 1])
    ids = np.empty(len(points), np.int64)
    ids[order] = np.cumsum(new) - 1
    return ids, ordered[new]


def near_pairs(points, radius: float):
    """Index pairs ``(i, j)``, ``i != j``, of points at most ``radius`` apart.

    One hashed grid of cell ``radius`` (one sort): a pair lies in the same
    or in neighbouring cells, found by binary search of the neighbour
    cells' keys.  Each unordered pair is returned once.

    Parameters
    ----------
    points : ndarray, shape (P, 2)
        Metres.
    radius : float
        Largest Euclidean distance of a pair, metres (``> 0``).

    Returns
    -------
    i, j : ndarray of int, shape (K,)
    """
    points = np.asarray(points, float).reshape(-1, 2)
    n = len(points)
    if n < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    x, y = points[:, 0], points[:, 1]
    x0, y0 = x.min(), y.min()
    span = max(x.max() - x0, y.max() - y0)
    cell = max(float(radius), float(span) / 2.0 ** 30)  # cell keys fit in int64
    cx = np.floor((x - x0) / cell).astype(np.int64)
    cy = np.floor((y - y0) / cell).astype(np.int64)
    width = int(cy.max()) + 3  # room for the -1 .. +1 row offsets
    key = cx * width + cy + 1
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    pairs_i, pairs_j = [], []
    for dx, dy in _STENCIL:  # positions in key order; sorted needles search fast
        target = sorted_key + (dx * width + dy)
        first = (np.arange(1, n + 1) if (dx, dy) == (0, 0)
                 else np.searchsorted(sorted_key, target, "left"))
        last = np.searchsorted(sorted_key, target, "right")
        count = np.maximum(last - first, 0)
        total = int(count.sum())
        if not total:
            continue
        pairs_i.append(np.repeat(order, count))
        start = np.repeat(first - (np.cumsum(count) - count), count)
        pairs_j.append(order[start + np.arange(total)])
    if not pairs_i:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    i, j = np.concatenate(pairs_i), np.concatenate(pairs_j)
    near = (x[i] - x[j]) ** 2 + (y[i] - y[j]) ** 2 <= float(radius) ** 2
    return i[near], j[near]


def _share_half_shifted_cell(p, q, cell):
    """Whether points ``p[k]`` and ``q[k]`` share a cell of one of the four
    grids of cell ``cell`` shifted by half a cell in x and/or y."""
    same = []
    for k in (0, 1):  # the four grids are the products of the per-axis shifts
        a, b = p[:, k] / cell, q[:, k] / cell
        same.append((np.floor(a) == np.floor(b)) | (np.floor(a + 0.5) == np.floor(b + 0.5)))
    return same[0] & same[1]


def snap_endpoints(segments, tolerance: float, collapse=None):
    """Move near-coincident endpoints to their cluster's mean.

    Endpoints are clustered on four half-shifted grids of cell ``tolerance``:
    two endpoints closer than ``tolerance / 2`` in x and y always join one
    cluster, endpoints more than ``tolerance * sqrt(2)`` apart never do
    directly (clusters chain).  Exactly equal endpoints are merged first
    (one lexsort), the candidate pairs of distinct points come from one
    hashed grid (:func:`near_pairs`) and are kept when they share a cell of
    one of the four grids.  A cluster of one distinct point is left exactly
    as drawn.

    Parameters
    ----------
    segments : ndarray, shape (N, 2, 2)
        Metres.
    tolerance : float
        Snapping distance, metres (``<= 0`` disables).
    collapse : ndarray of bool, shape (N,), optional
        Segments whose two endpoints are joined too (short segments collapse
        to a point and their neighbours stay connected).

    Returns
    -------
    snapped : ndarray, shape (N, 2, 2)
    moved : int
        Number of endpoints that moved.
    """
    pts = np.asarray(segments, float).reshape(-1, 2)
    if tolerance <= 0 or len(pts) < 2:
        return np.array(segments, float, copy=True), 0
    ids, unique = vertex_ids(pts)
    a, b = near_pairs(unique, tolerance * np.sqrt(2.0) * (1 + 1e-9))  # candidates
    same = _share_half_shifted_cell(unique[a], unique[b], tolerance)
    a, b = a[same], b[same]
    if collapse is not None and np.any(collapse):
        k = np.flatnonzero(collapse)
        a, b = np.concatenate([a, ids[2 * k]]), np.concatenate([b, ids[2 * k + 1]])
    if not len(a):
        return pts.reshape(np.shape(segments)).copy(), 0
    labels = _components(len(unique), a, b)
    grouped = np.bincount(labels, minlength=len(unique)) > 1  # distinct points per cluster
    labels = labels[ids]
    counts = np.bincount(labels, minlength=len(unique))
    mean = np.stack([np.bincount(labels, pts[:, k], minlength=len(unique)) for k in (0, 1)], 1)
    mean /= np.maximum(counts, 1)[:, None]
    snapped = pts.copy()
    move = grouped[labels]
    snapped[move] = mean[labels[move]]
    moved = int(np.count_nonzero((snapped[:, 0] != pts[:, 0]) | (snapped[:, 1] != pts[:, 1])))
    return snapped.reshape(np.shape(segments)), moved


def category_codes(values):
    """Integer code per value, equal exactly when the values are equal.

    A hash table over the values (no sort, no conversion of object arrays
    to fixed-width strings).

    Parameters
    ----------
    values : array_like, shape (N,)
        Hashable values (layer names, face kinds, ...).

    Returns
    -------
    codes : ndarray of int, shape (N,)
        ``0 .. K-1`` in order of first appearance.
    k : int
        Number of distinct values.
    """
    items = np.asarray(values, dtype=object).ravel().tolist()
    if items and items.count(items[0]) == len(items):  # one value (faces all "auto"): no table
        return np.zeros(len(items), np.int64), 1
    table = {v: k for k, v in enumerate(dict.fromkeys(items))}  # distinct, first-seen order
    return np.fromiter(map(table.__getitem__, items), np.int64, len(items)), len(table)


def candidate_pairs(seg, tolerance):
    """Index pairs (i != j) of segments whose bounding boxes, grown by
    ``tolerance``, overlap (touching counts), both orders of each pair.

    A sweep along x (boxes sorted by their left edge, each paired with the
    boxes starting inside its x-range, then filtered on y); a shapely STRtree
    when the sweep would test more than :data:`SWEEP_CANDIDATES_PER_SEGMENT`
    boxes per segment.  Both give the same set of pairs (in another order).
    """
    lo = np.minimum(seg[:, 0], seg[:, 1]) - tolerance
    hi = np.maximum(seg[:, 0], seg[:, 1]) + tolerance
    n = len(seg)
    if n < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    order = np.argsort(lo[:, 0], kind="stable")
    lo, hi = lo[order], hi[order]
    first = np.arange(1, n + 1)
    count = np.searchsorted(lo[:, 0], hi[:, 0], side="right") - first
    total = np.cumsum(count)
    if total[-1] > SWEEP_CANDIDATES_PER_SEGMENT * n:
        return _tree_pairs(lo, hi, order)
    lo_y, hi_y = np.ascontiguousarray(lo[:, 1]), np.ascontiguousarray(hi[:, 1])
    cuts = np.searchsorted(total, np.arange(_SWEEP_CHUNK, total[-1], _SWEEP_CHUNK), side="right")
    edges = np.unique(np.concatenate([[0], cuts, [n]]))
    found_a, found_b = [], []
    for r0, r1 in zip(edges[:-1].tolist(), edges[1:].tolist()):  # small temporaries: fast
        c = count[r0:r1]
        a = np.repeat(np.arange(r0, r1), c)
        b = np.arange(len(a)) - np.repeat(np.cumsum(c) - c - first[r0:r1], c)
        meet = lo_y[b] <= hi_y[a]
        meet &= lo_y[a] <= hi_y[b]
        found_a.append(a[meet])
        found_b.append(b[meet])
    a, b = order[np.concatenate(found_a)], order[np.concatenate(found_b)]
    return np.concatenate([a, b]), np.concatenate([b, a])


def _tree_pairs(lo, hi, order):
    """:func:`candidate_pairs` of boxes ``lo``/``hi`` (rows of ``order``) by STRtree."""
    import shapely

    boxes = shapely.linestrings(np.stack([lo, hi], 1))  # a box's diagonal: its envelope
    i, j = shapely.STRtree(boxes).query(boxes)
    keep = i != j
    return order[i[keep]], order[j[keep]]


def split_segments(segments, tolerance: float = 0.005):
    """Split segments where others cross or touch them (within ``tolerance``).

    Parameters
    ----------
    segments : ndarray, shape (N, 2, 2)
        Metres, non-degenerate.
    tolerance : float
        Distance within which an endpoint touching a segment splits it, metres.

    Returns
    -------
    pieces : ndarray, shape (M, 2, 2)
        In order of parent, then along it; endpoints closer than
        ``tolerance`` are made identical, so the pieces are noded exactly.
    parent : ndarray of int, shape (M,)
    """
    seg = np.asarray(segments, float).reshape(-1, 2, 2)
    i, j = candidate_pairs(seg, tolerance)
    i, j = i[i < j], j[i < j]  # each unordered pair once: a crossing cuts both
    p, r = seg[i, 0], seg[i, 1] - seg[i, 0]
    q, s = seg[j, 0], seg[j, 1] - seg[j, 0]
    len_r, len_s = np.hypot(r[:, 0], r[:, 1]), np.hypot(s[:, 0], s[:, 1])
    cross = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
    qp = q - p
    crossing = np.abs(cross) > 1e-9 * len_r * len_s
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / cross
        u = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / cross
        eps_j, eps_i = tolerance / len_s, tolerance / len_r
    hit = crossing & (u >= -eps_j) & (u <= 1 + eps_j) & (t >= -eps_i) & (t <= 1 + eps_i)
    cuts_seg, cuts_t = [i[hit], j[hit]], [t[hit], u[hit]]
    for (a, base, d, n), ends in (((i, p, r, len_r), (q, q + s)), ((j, q, s, len_s), (p, p + r))):
        for end in ends:  # endpoints of the pair's other segment lying on segment a
            rel = end - base
            along = (rel[:, 0] * d[:, 0] + rel[:, 1] * d[:, 1]) / n ** 2
            on = np.abs(rel[:, 0] * d[:, 1] - rel[:, 1] * d[:, 0]) / n <= tolerance
            cuts_seg.append(a[on])
            cuts_t.append(along[on])
    pieces, parent = _cut(seg, np.concatenate(cuts_seg), np.concatenate(cuts_t), tolerance)
    pieces, _ = snap_endpoints(pieces, 2 * tolerance)
    keep = (pieces[:, 1, 0] != pieces[:, 0, 0]) | (pieces[:, 1, 1] != pieces[:, 0, 1])
    return pieces[keep], parent[keep]


def _cut(seg, cut_seg, cut_t, tolerance):
    """Pieces between sorted cut parameters; cuts within ``tolerance`` of an
    end or of the previous cut are dropped."""
    n = len(seg)
    length = np.hypot(*(seg[:, 1] - seg[:, 0]).T)
    margin = tolerance / length[cut_seg]
    inner = (cut_t > margin) & (cut_t < 1 - margin)
    all_seg = np.concatenate([np.arange(n), np.arange(n), cut_seg[inner]])
    all_t = np.concatenate([np.zeros(n), np.ones(n), cut_t[inner]])
    order = np.lexsort((all_t, all_seg))
    all_seg, all_t = all_seg[order], all_t[order]
    gap = np.r_[np.inf, np.diff(all_t) * length[all_seg[1:]]]
    new_seg = np.r_[True, all_seg[1:] != all_seg[:-1]]
    keep = new_seg | (gap > tolerance) | (all_t == 1.0)
    all_seg, all_t = all_seg[keep], all_t[keep]
    piece = all_seg[1:] == all_seg[:-1]
    lo, hi, parent = all_t[:-1][piece], all_t[1:][piece], all_seg[1:][piece]
    d = seg[parent, 1] - seg[parent, 0]
    pieces = np.stack([seg[parent, 0] + lo[:, None] * d, seg[parent, 0] + hi[:, None] * d], 1)
    return pieces, parent
