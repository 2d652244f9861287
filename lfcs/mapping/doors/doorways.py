"""Wall lines drawn through a doorway, cut over its opening (pure).

Some plans draw their walls straight through the doorways (hal9k-hackerspace:
single-line walls, the jambs short ticks across them).  With the door symbols
left out (:mod:`lfcs.mapping.doors`) such a doorway is still closed by the
wall line.  Once a door is found, its closed leaf (hinge -> far jamb, the
leaf's width) says where the opening is.  A segment runs across it when it is

* nearly parallel to the closed leaf (within :data:`PARALLEL_DEG`),
* with the hinge and the far jamb both within :data:`WALL_OFFSET` metres of
  its line (a wall's thickness: either face of a double-line wall),
* covering the opening from the hinge to the far jamb, short of either by at
  most :data:`ON_LINE` metres (a wall that stops at a jamb, a frame's or a
  leaf's short pieces, furniture beside the doorway are kept whole);

and the closed leaf lies **in** the wall these segments draw: the hinge and
the far jamb each on one of them (within :data:`ON_LINE` metres) or between
two (a leaf drawn beside a wall it does not pass through is no doorway in
it).  A wall line split inside the doorway (neither piece covering it) is
not cut.  Such segments are cut between the points of their line nearest the
hinge and the far jamb (:func:`doorway_cuts`, :func:`cut_segments`; a piece
left shorter than :data:`ON_LINE`, between two doorways, goes too);
:func:`open_doorways` does it to a :class:`~lfcs.mapping.plan.Plan`.  A plan
whose walls stop at the jambs is returned unchanged.

Segments are ``(N, 2, 2)`` arrays in metres.
"""

from __future__ import annotations

import math

import numpy as np

from lfcs.geometry import segment_lengths, segment_normals

__all__ = ["doorway_cuts", "cut_segments", "open_doorways", "WALL_OFFSET", "PARALLEL_DEG",
           "ON_LINE"]

#: Farthest the hinge and the far jamb may be from a wall line cut through, metres.
WALL_OFFSET = 0.3
#: Largest angle between a wall line cut and the closed leaf, degrees (hal9k's doors,
#: drawn by hand, close up to 2.3 degrees off their wall).
PARALLEL_DEG = 3.0
#: How far the hinge and the far jamb may lie outside the wall they open, and how short
#: of them a wall line cut may stop, metres.
ON_LINE = 0.05


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


def _crossings(seg, leaf, offset, on_line, parallel_deg):
    """Segment-door pairs as :func:`doorway_cuts` describes, before the in-the-wall test.

    Returns ``(i, door, lo, hi, side)``: the pairs, the span cut (parameters of
    ``start -> end``) and ``side``, shape (K, 2): where the segment's line lies
    from the hinge and from the far jamb along the leaf's left normal, metres.
    """
    import shapely

    tree = shapely.STRtree(shapely.linestrings(seg))
    door, i = tree.query(shapely.linestrings(leaf), predicate="dwithin", distance=offset)
    a, v = seg[i, 0], seg[i, 1] - seg[i, 0]
    length = segment_lengths(seg[i, 0], seg[i, 1])
    n = segment_normals(seg[i, 0], seg[i, 1], on_degenerate="nan")  # NaN: never cut
    leaf_normal = segment_normals(leaf[door, 0], leaf[door, 1], on_degenerate="nan")
    ok = np.abs(_dot(leaf_normal, v)) <= math.sin(math.radians(parallel_deg)) * length
    sign = np.sign(_dot(n, leaf_normal))
    s, side = [], []
    for end in (0, 1):  # hinge and far jamb within `offset` of the segment's line
        rel = leaf[door, end] - a
        side.append(-_dot(rel, n) * sign)
        ok &= np.abs(side[-1]) <= offset
        s.append(_dot(rel, v) / np.maximum(_dot(v, v), 1e-300))
    lo, hi = np.minimum(*s), np.maximum(*s)
    slack = on_line / np.where(length > 0, length, np.inf)
    ok &= (lo >= -slack) & (hi <= 1.0 + slack) & (hi - lo > slack)  # from jamb to jamb
    lo, hi = np.clip(lo, 0.0, 1.0), np.clip(hi, 0.0, 1.0)
    return i[ok], door[ok], lo[ok], hi[ok], np.column_stack(side)[ok]


def doorway_cuts(segments, leaves, *, offset: float = WALL_OFFSET,
                 parallel_deg: float = PARALLEL_DEG, on_line: float = ON_LINE):
    """Where segments run across the doorways of closed leaves (the module's rules).

    Parameters
    ----------
    segments : array_like, shape (N, 2, 2)
        Metres.
    leaves : array_like, shape (D, 2, 2)
        Each door's closed leaf, hinge -> far jamb, metres
        (:func:`lfcs.mapping.doors.closed_leaves`).
    offset, on_line : float
        Metres (:data:`WALL_OFFSET`, :data:`ON_LINE`).
    parallel_deg : float
        Degrees (:data:`PARALLEL_DEG`).

    Returns
    -------
    seg, door : ndarray of int, shape (K,)
        The segment cut and the door whose opening it crosses, by segment.
    lo, hi : ndarray, shape (K,)
        The span cut, as parameters ``0 <= lo < hi <= 1`` of ``start -> end``.
    """
    seg = np.asarray(segments, float).reshape(-1, 2, 2)
    leaf = np.asarray(leaves, float).reshape(-1, 2, 2)
    if not len(seg) or not len(leaf):
        return np.zeros(0, int), np.zeros(0, int), np.zeros(0), np.zeros(0)
    i, door, lo, hi, side = _crossings(seg, leaf, offset, on_line, parallel_deg)
    top = np.full((len(leaf), 2), -np.inf)
    bottom = np.full((len(leaf), 2), np.inf)
    np.maximum.at(top, door, side)
    np.minimum.at(bottom, door, side)
    inside = np.all((top >= -on_line) & (bottom <= on_line), axis=1)[door]
    order = np.lexsort((door[inside], i[inside]))
    return tuple(x[inside][order] for x in (i, door, lo, hi))


def _kept_spans(lo, hi, shortest):
    """``(start, stop)`` parameters of ``[0, 1]`` left when the spans ``lo..hi`` are cut,
    none shorter than ``shortest`` (a parameter too)."""
    order = np.argsort(lo, kind="stable")
    kept, at = [], 0.0
    for a, b in zip(lo[order], hi[order]):
        if a - at >= shortest and a > at:
            kept.append((at, a))
        at = max(at, b)
    if 1.0 - at >= shortest and at < 1.0:
        kept.append((at, 1.0))
    return kept


def cut_segments(segments, seg, lo, hi, shortest: float = 0.0):
    """The segments with the spans ``lo..hi`` of segments ``seg`` cut out.

    Parameters
    ----------
    segments : array_like, shape (N, 2, 2)
        Metres.
    seg : array_like of int, shape (K,)
        The segment of each span (as :func:`doorway_cuts` returns).
    lo, hi : array_like, shape (K,)
        Parameters ``0 <= lo <= hi <= 1`` along ``start -> end``.
    shortest : float
        Metres: a piece left shorter (a sliver between two doorways cut, the
        end of a wall drawn past a jamb) is cut out too.

    Returns
    -------
    pieces : ndarray, shape (M, 2, 2)
        Metres, in the order of the segments they come from; a segment not cut
        is itself (the same coordinates, bit for bit), a cut one the pieces
        left, its own ends kept exactly.
    parent : ndarray of int, shape (M,)
        The segment each piece comes from.
    removed : float
        Length cut out, metres.
    """
    segments = np.asarray(segments, float).reshape(-1, 2, 2)
    seg, lo, hi = np.asarray(seg, int), np.asarray(lo, float), np.asarray(hi, float)
    pieces, parent = list(segments), list(range(len(segments)))
    removed = 0.0
    for j in np.unique(seg)[::-1]:  # from the last, so earlier indices stay valid
        a, b = segments[j]
        length = float(np.hypot(*(b - a)))
        spans = _kept_spans(lo[seg == j], hi[seg == j], shortest / max(length, 1e-300))
        point = {0.0: a, 1.0: b}
        new = [np.stack([point.get(s, a + s * (b - a)), point.get(t, a + t * (b - a))])
               for s, t in spans]
        removed += length * (1.0 - sum(t - s for s, t in spans))
        pieces[j:j + 1], parent[j:j + 1] = new, [int(j)] * len(new)
    out = np.stack(pieces).reshape(-1, 2, 2) if pieces else np.zeros((0, 2, 2))
    return out, np.asarray(parent, int), removed


def open_doorways(plan, leaves, **tolerances):
    """``plan`` with its segments cut over the doorways of ``leaves``.

    Parameters
    ----------
    plan : lfcs.mapping.plan.Plan
        The segments left once the door symbols are out.
    leaves : array_like, shape (D, 2, 2)
        The closed leaves of the doors found, hinge -> far jamb, metres.
    **tolerances
        ``offset``, ``parallel_deg``, ``on_line`` of :func:`doorway_cuts`.

    Returns
    -------
    plan : Plan
        ``plan`` itself when nothing runs across a doorway; otherwise its
        segments cut, each piece with the attributes (layer, handle, heights,
        ...) of the segment it comes from; no piece shorter than ``on_line``
        is left (a sliver between the two leaves of a double door).
    counts : dict
        ``{"cut_segments": int, "cut_doorways": int, "cut_m": float}``: the
        segments cut, the doorways they crossed and the length cut out (metres).
    """
    seg, door, lo, hi = doorway_cuts(plan.segments, leaves, **tolerances)
    counts = {"cut_segments": len(np.unique(seg)), "cut_doorways": len(np.unique(door)),
              "cut_m": 0.0}
    if not len(seg):
        return plan, counts
    pieces, parent, removed = cut_segments(plan.segments, seg, lo, hi,
                                           tolerances.get("on_line", ON_LINE))
    out = plan.select(parent)
    out.segments = pieces
    counts["cut_m"] = float(removed)
    return out, counts
