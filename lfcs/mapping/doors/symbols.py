"""Door symbols in a floor plan: swings with their leaves, door blocks, closed leaves (pure).

A door is drawn as a leaf and the arc it swings through, usually as a block
reference.  Read as lines, the symbol closes its doorway at every height; the
plan readers leave door symbols out (:func:`apply_doors`), so doorways stay
open:

* a **door swing** (:func:`door_swings`) is a flattened arc of :data:`SWEEP`
  with a leaf -- a segment from its centre to one of its ends -- whose other
  end (the far jamb) touches other geometry: the closed door spans a gap;
* a swing drawn **off its hinge** (:func:`_off_centre_leaves`: an arc from the
  far jamb to the leaf's tip whose centre lies on the doorway, the closed
  leaf's line, at least about half way from the far jamb to the hinge -- a
  three-point arc drawn by eye; a small arc rounding a corner is none) is one
  too, its leaf a segment from an arc end to a hinge as far from the other end;
* a block reference holding a swing and no larger than
  :data:`MAX_SYMBOL_EXTENT` times its radius is a door symbol whole;
* everything on a layer of role ``doors`` (:mod:`lfcs.mapping.roles`) is one.

Segments are ``(N, 2, 2)`` arrays in metres; arcs are runs of equal chords as
the readers flatten them (:func:`lfcs.mapping.plausibility.arc_runs`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from lfcs.mapping.doors.doorways import open_doorways
from lfcs.mapping.plausibility import arc_runs

__all__ = ["DoorSwings", "door_swings", "door_symbols", "closed_leaves", "apply_doors", "SWEEP",
           "LEAF_TOL", "LEAF_COS", "JAMB_TOL", "MAX_SYMBOL_EXTENT", "CLOSED_DOOR_Z"]

#: Sweep of a door swing, radians (a quarter turn, drawn loosely).
SWEEP = (math.radians(10.0), math.radians(120.0))
#: How far a leaf's ends may be from the arc's centre and end, share of the radius.
LEAF_TOL = 0.15
#: Cosine of the largest angle between a leaf and the nearer end of its arc (15 degrees).
LEAF_COS = math.cos(math.radians(15.0))
#: How far the far jamb may be from the closed leaf's end, share of the radius.
JAMB_TOL = 0.25
#: Largest block reference taken whole as a door symbol: its extent over its swing radius.
MAX_SYMBOL_EXTENT = 2.6


@dataclass(frozen=True)
class DoorSwings:
    """Door swings found in an ``(N, 2, 2)`` segment array (metres).

    Attributes
    ----------
    center, open_end, closed_end : ndarray, shape (A, 2)
        The hinge, the end the leaf is drawn to, and the other end: a closed
        leaf runs from ``center`` to ``closed_end`` across the doorway.
    radius : ndarray, shape (A,)
        Metres (the door width).
    chords : ndarray of int, shape (A, 2)
        ``[first, stop)`` segment indices of each swing's arc.
    leaf : ndarray of int, shape (A,)
        Index of each swing's leaf segment.
    across : ndarray of int, shape (A,)
        Index of a segment drawn across the doorway from the hinge to
        ``closed_end`` (a threshold, or a wall line drawn through), ``-1``: none.
    """

    center: np.ndarray
    radius: np.ndarray
    open_end: np.ndarray
    closed_end: np.ndarray
    chords: np.ndarray
    leaf: np.ndarray
    across: np.ndarray

    def __len__(self) -> int:
        return len(self.radius)

    def segments(self) -> np.ndarray:
        """``(N_symbol,)`` indices of the arcs' chords and the leaves."""
        runs = [np.arange(a, b) for a, b in self.chords]
        extra = [self.leaf, self.across[self.across >= 0]]
        return np.unique(np.concatenate(runs + extra)) if len(self) else np.zeros(0, int)

    def select(self, mask) -> "DoorSwings":
        return DoorSwings(*(np.asarray(v)[mask] for v in vars(self).values()))


def _arms(seg, cands, k, center, ends, radius, tol):
    """Among segments ``cands`` (end ``k`` at the centre): the first reaching each arc end.

    A segment reaches an end when it is ``radius`` long within ``2 * tol``
    and points within :data:`LEAF_COS` of that end; ``-1``: none.
    """
    out = seg[cands, 1 - k] - center
    length = np.hypot(*out.T)
    arm = ends - center
    cos = (out @ arm.T) / np.maximum(length[:, None] * np.hypot(*arm.T)[None], 1e-300)
    good = (np.abs(length / radius - 1.0) <= 2 * tol)[:, None] & (cos >= LEAF_COS)
    return [cands[int(np.flatnonzero(good[:, e])[0])] if good[:, e].any() else -1
            for e in (0, 1)]


def _continued(seg, i, tree, reach) -> bool:
    """Whether a segment parallel to ``seg[i]`` starts or ends at one of its ends (a wall)."""
    u = seg[i, 1] - seg[i, 0]
    u = u / max(float(np.hypot(*u)), 1e-300)
    for p in seg[i]:
        for j in tree.query_ball_point(p, reach):
            j //= 2
            v = seg[j, 1] - seg[j, 0]
            if j != i and abs(float(u @ v)) >= 0.995 * float(np.hypot(*v)) > 0:
                return True
    return False


def _preference(seg, cands, radius, prefer, a) -> np.ndarray:
    """The order to try leaf candidates in: those sharing the arc's codes (``prefer``:
    ``[(per-segment codes, per-arc codes), ...]``) first, then by how close their length
    is to ``radius``."""
    off = np.abs(np.hypot(*(seg[cands, 1] - seg[cands, 0]).T) / radius - 1.0)
    keys = [off] + [codes[cands] != arc_codes[a] for codes, arc_codes in reversed(prefer)]
    return np.lexsort(keys)


def _leaves(seg, center, ends, radius, tol, prefer=()):
    """Per arc: the leaf, the line across the doorway if drawn, and the leaf's end.

    Returns ``(leaf, across, which)``: segment indices (``-1``: none) and the
    index (0, 1) of the arc end the leaf is drawn to.  When lines from the
    centre reach both ends, the one a parallel segment continues (a wall
    drawn through the doorway) is the line across, the other the leaf.
    ``prefer``: codes (the block reference, the layer) a leaf shares with its arc
    is tried first (the door block's own leaf before a floor joint through the hinge).
    """
    from scipy.spatial import cKDTree

    n = len(center)
    leaf, across, which = np.full(n, -1), np.full(n, -1), np.zeros(n, int)
    if not len(seg) or not n:
        return leaf, across, which
    tree = cKDTree(seg.reshape(-1, 2))
    for a in range(n):
        reach = tol * radius[a]
        near = np.asarray(tree.query_ball_point(center[a], reach), int)
        near = near[_preference(seg, near // 2, radius[a], prefer, a)]
        arms = [-1, -1]
        for k in (0, 1):
            cands = near[near % 2 == k] // 2
            if len(cands):
                found = _arms(seg, cands, k, center[a], ends[a], radius[a], tol)
                arms = [arms[e] if arms[e] >= 0 else found[e] for e in (0, 1)]
        if arms[0] < 0 and arms[1] < 0:
            continue
        w = 0 if arms[0] >= 0 else 1
        if arms[0] >= 0 and arms[0] == arms[1]:  # an arc narrower than LEAF_COS: one line
            j = arms[0]                          # reaches both ends; it is drawn to the nearer
            far = seg[j, 1] if np.hypot(*(seg[j, 0] - center[a])) <= reach else seg[j, 0]
            w = int(np.argmin(np.hypot(*(ends[a] - far).T)))
            arms[1 - w] = -1
        elif arms[0] >= 0 and arms[1] >= 0 and _continued(seg, arms[0], tree, reach):
            w = 1
        leaf[a], across[a], which[a] = arms[w], arms[1 - w], w
    return leaf, across, which


def _off_centre_leaves(seg, center, ends, radius, tol, todo):
    """Leaves of arcs drawn off their hinge (only arcs ``todo``): the arc runs from the far
    jamb to the leaf's tip, its centre on the doorway between the hinge and the far jamb.

    A leaf is a segment ``tip -> hinge`` of length ``L`` whose tip lies within
    ``tol * L`` of an arc end, whose hinge lies ``L`` (within ``2 * tol``) from
    the other arc end (the closed door spans the doorway), with the arc's centre
    within ``tol * L`` of the doorway ``hinge -> other end`` and the arc's middle
    ``L`` (within ``2 * tol``) from the hinge (the arc follows the swing).  The
    arc's radius is at least ``(1/2 - tol) * L``: its centre lies at least about
    half way from the far jamb to the hinge (a small arc rounding the corner of
    two lines, its centre near their corner, is no swing).

    Returns ``(leaf, which, hinge)``: per arc the leaf (``-1``: none), the arc end
    at its tip, and the hinge (metres).
    """
    from scipy.spatial import cKDTree

    n = len(center)
    leaf, which, hinge = np.full(n, -1), np.zeros(n, int), np.zeros((n, 2))
    if not len(seg) or not n:
        return leaf, which, hinge
    tree = cKDTree(seg.reshape(-1, 2))
    length = np.hypot(*(seg[:, 1] - seg[:, 0]).T)
    for a in np.flatnonzero(todo):
        chord = ends[a, 1] - ends[a, 0]
        mid_dir = (ends[a, 0] + ends[a, 1]) / 2 - center[a]
        norm = float(np.hypot(*mid_dir))
        mid = center[a] + radius[a] * mid_dir / norm if norm > 0 else ends[a, 0] + chord / 2
        best = None
        for e in (0, 1):
            for v in tree.query_ball_point(ends[a, e], 4 * tol * radius[a]):
                j, k = divmod(v, 2)
                span = length[j]
                if span <= 0 or np.hypot(*(seg[j, k] - ends[a, e])) > tol * span \
                        or radius[a] < (0.5 - tol) * span:  # a rounded corner, no swing
                    continue
                h, closed = seg[j, 1 - k], ends[a, 1 - e]
                if abs(np.hypot(*(closed - h)) / span - 1.0) > 2 * tol:
                    continue
                if abs(np.hypot(*(mid - h)) / span - 1.0) > 2 * tol:
                    continue
                d = closed - h
                t = min(max(float((center[a] - h) @ d) / max(float(d @ d), 1e-300), 0.0), 1.0)
                off = float(np.hypot(*(h + t * d - center[a])))
                if off <= tol * span and (best is None or off < best[0]):
                    best = (off, j, e, h)
        if best is not None:
            _, leaf[a], which[a], hinge[a] = best
    return leaf, which, hinge


def _jambed(seg, own, closed_end, reach) -> np.ndarray:
    """Per swing: whether a segment other than its own passes within ``reach`` of ``closed_end``."""
    import shapely

    out = np.zeros(len(closed_end), bool)
    if not len(closed_end) or not len(seg):
        return out
    tree = shapely.STRtree(shapely.linestrings(seg))
    pairs = tree.query(shapely.points(closed_end), predicate="dwithin", distance=float(reach.max()))
    for i, j in zip(*pairs):
        if not out[i] and j not in own[i]:
            a, d = seg[j, 0], seg[j, 1] - seg[j, 0]
            t = min(max(float((closed_end[i] - a) @ d) / max(float(d @ d), 1e-300), 0.0), 1.0)
            out[i] = float(np.hypot(*(a + t * d - closed_end[i]))) <= reach[i]
    return out


def door_swings(segments, *, group=None, code=None, sweep=SWEEP, leaf_tol: float = LEAF_TOL,
                jamb_tol: float = JAMB_TOL) -> DoorSwings:
    """Door swings: arcs of ``sweep`` radians with a leaf from the centre to an end,
    whose closed leaf ends at other geometry (the far jamb of a doorway).

    Parameters
    ----------
    segments : array_like, shape (N, 2, 2)
        Metres; arcs as runs of consecutive equal chords (as plan readers flatten them).
    group, code : array_like of int, shape (N,), optional
        Each segment's block reference and layer (any codes): a leaf in its arc's
        block, then on its arc's layer, is preferred.
    sweep : (float, float)
        Least and largest sweep of a swing, radians.
    leaf_tol, jamb_tol : float
        Shares of the radius (:data:`LEAF_TOL`, :data:`JAMB_TOL`).
    """
    seg = np.asarray(segments, float).reshape(-1, 2, 2)
    first, count, center, radius, swept, ends = arc_runs(seg)
    ok = (swept >= sweep[0]) & (swept <= sweep[1])
    first, count, center, radius, ends = first[ok], count[ok], center[ok], radius[ok], ends[ok]
    prefer = [(np.asarray(c).reshape(-1), np.asarray(c).reshape(-1)[first])
              for c in (group, code) if c is not None]
    leaf, across, which = _leaves(seg, center, ends, radius, leaf_tol, prefer)
    off_leaf, off_which, hinge = _off_centre_leaves(seg, center, ends, radius, leaf_tol, leaf < 0)
    off = off_leaf >= 0
    if off.any():  # the swing is the door's: centred on its hinge, the leaf's length
        center, radius = center.copy(), radius.copy()
        leaf[off], which[off], center[off] = off_leaf[off], off_which[off], hinge[off]
        radius[off] = np.hypot(*(ends[off, 1 - which[off]] - hinge[off]).T)
    idx = np.arange(len(leaf))
    chords = np.column_stack([first, first + count])
    swings = DoorSwings(center, radius, ends[idx, which], ends[idx, 1 - which], chords, leaf,
                        across).select(leaf >= 0)
    own = [np.append(np.arange(a, b), l) for (a, b), l in zip(swings.chords, swings.leaf)]
    jambed = _jambed(seg, own, swings.closed_end, jamb_tol * swings.radius)
    return swings.select(jambed)


def door_symbols(segments, group, door_layer, *, code=None,
                 max_extent: float = MAX_SYMBOL_EXTENT):
    """Which segments are door symbols, and the swings that show where doors close.

    Parameters
    ----------
    segments : array_like, shape (N, 2, 2)
        Metres.
    group : array_like of int, shape (N,)
        The block reference each segment comes from (``-1``: none); a block
        reference holding a swing and no larger than ``max_extent`` times its
        radius is a door symbol whole (leaf, frame, swing, on any layer).
    door_layer : array_like of bool, shape (N,)
        The segment (or its block reference) is on a layer of role ``doors``:
        a door symbol whatever its geometry.
    code : array_like of int, shape (N,), optional
        Each segment's layer, for :func:`door_swings`.

    Returns
    -------
    symbol : ndarray of bool, shape (N,)
    swings : DoorSwings
        Every swing found (on door layers too); :func:`closed_leaves` gives
        their closed leaves.
    """
    seg = np.asarray(segments, float).reshape(-1, 2, 2)
    group = np.asarray(group, int).reshape(-1)
    symbol = np.asarray(door_layer, bool).reshape(-1).copy()
    swings = door_swings(seg, group=group, code=code)
    symbol[swings.segments()] = True
    in_group = group[swings.chords[:, 0]]  # the block reference of the swing's arc
    doors = np.unique(in_group[in_group >= 0])
    if len(doors):
        member = np.isin(group, doors)
        which = np.searchsorted(doors, group[member])
        pts = seg[member]
        lo, hi = np.full((len(doors), 2), np.inf), np.full((len(doors), 2), -np.inf)
        np.minimum.at(lo, which, pts.min(axis=1))
        np.maximum.at(hi, which, pts.max(axis=1))
        widest = np.zeros(len(doors))
        np.maximum.at(widest, np.searchsorted(doors, in_group[in_group >= 0]),
                      swings.radius[in_group >= 0])
        small = np.max(hi - lo, axis=1) <= max_extent * widest
        symbol[member] |= small[which]
    return symbol, swings


def closed_leaves(swings: DoorSwings) -> np.ndarray:
    """``(A, 2, 2)``: each door shut, a leaf from the hinge across the doorway (metres)."""
    return np.stack([swings.center, swings.closed_end], axis=1).reshape(-1, 2, 2)


#: Height interval of a closed door's leaf, metres.
CLOSED_DOOR_Z = (0.0, 2.1)


def apply_doors(plan, group, door_layer, mode: str = "open", keep=None, code=None):
    """``plan`` with its door symbols left out (and, ``mode="closed"``, closed leaves added).

    Parameters
    ----------
    plan : lfcs.mapping.plan.Plan
        Every segment of the source, the deselected layers' too: a door block's
        swing on a layer left out still makes the block a door.
    group, door_layer : array_like, shape (N,)
        As for :func:`door_symbols`.
    mode : {"open", "closed"}
    keep : array_like of bool, shape (N,), optional
        The segments selected (layers); default all.
    code : array_like of int, shape (N,), optional
        Each segment's layer, for :func:`door_swings`.

    Returns
    -------
    Plan
        The kept segments that are not door symbols, then (``closed``) one
        closed leaf per swing whose leaf is kept: its leaf's layer, handle and
        sigma, over :data:`CLOSED_DOOR_Z`, opaque; (``open``) the segments
        running across a doorway cut over it (:func:`lfcs.mapping.doors.doorways.open_doorways`).
        ``doors`` holds every swing's closed leaf (``(D, 2, 2)``, metres);
        ``counts["doors"]`` the swings, the kept segments left out as symbols,
        the leaves added and (``open``) the segments cut.
    """
    from lfcs.mapping.plan import Plan

    keep = np.ones(len(plan), bool) if keep is None else np.asarray(keep, bool)
    symbol, swings = door_symbols(plan.segments, group, door_layer, code=code)
    leaves = closed_leaves(swings)
    out = plan.select(keep & ~symbol)
    counts = {"swings": len(swings), "symbol_segments": int((keep & symbol).sum()), "closed": 0}
    if mode != "closed":  # wall lines drawn through a doorway are cut over its opening
        out, cut = open_doorways(out, leaves)
        counts.update(cut)
    shut = swings.leaf[keep[swings.leaf]] if mode == "closed" else np.zeros(0, int)
    if len(shut):
        n = len(shut)
        parts = {"segments": leaves[keep[swings.leaf]], "layer": plan.layer[shut],
                 "handle": plan.handle[shut], "z": np.tile(CLOSED_DOOR_Z, (n, 1)),
                 "transparent": np.zeros(n, bool), "faces": np.full(n, "auto", dtype=object),
                 "sigma": plan.sigma[shut]}
        merged = {k: np.concatenate([getattr(out, k), v]) for k, v in parts.items()}
        out = Plan(**merged, **{f.name: getattr(out, f.name) for f in fields(Plan)
                                if f.name not in merged})
        counts["closed"] = n
    out.doors = leaves
    out.counts = {**plan.counts, "doors": counts}
    return out
