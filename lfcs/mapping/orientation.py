"""Orientation of plan segments: which side of each wall line is free space.

A face's normal points away from the solid it bounds.  The rule, applied to
the segments whose ``faces`` is ``"auto"``:

1. **Regions** (:mod:`lfcs.mapping.regions`).  The outlines are noded and polygonized (shapely) into the
   faces of the planar arrangement.  A region is **solid** when it is *thin*
   (its largest inscribed circle is at most ``max_wall_thickness`` across:
   a wall drawn as a double line, a glass pane) or *small* (area at most
   ``max_solid_area``: a column circle, a desk).  Every other region, and
   everything outside all regions (the exterior), is **free**: the interior
   of a room is a closed polygon but it is wide, so it is free.  A region
   holding a free-space **seed** point is free whatever its shape.
2. **Pieces.**  Each segment is split where other segments cross or touch
   it; a piece on the ring of a region has that region on one side (the
   ring's orientation says which), a piece on no ring (a dangling line)
   lies inside one region (point in polygon of its midpoint):

   * solid on one side, free on the other: one face towards the free side
     (rule ``"solid-boundary"``, or ``"seed"`` when the free side is free
     only because of a seed);
   * free on both sides: a wall drawn as a single line, two-sided: both
     faces, ``two_sided`` (rule ``"two-sided"``);
   * solid on both sides (a line inside a wall's poche): no face
     (counted as ``inside_solid``);
   * a two-sided piece with a parallel two-sided partner closer than
     ``max_pair_gap`` that overlaps most of it is one line of a double-line
     wall whose ends are not closed: one face, away from the partner (rule
     ``"parallel-pair"``); a piece with partners on both sides (the middle
     line of a wall drawn with three lines) gives none.
3. **Heights.**  Regions depend on which segments exist at a height (a desk
   against a wall hides that wall face below 0.75 m only), so the rule runs
   once per height band in which the set of segments is constant and the
   results are joined: a face's ``z`` is the union of the bands where it was
   found, and consecutive pieces with the same result are re-joined.

Segments with ``faces`` ``"left"``/``"right"``/``"both"`` keep the given
orientation (rule ``"given"``).  Every face is returned with free space on
the left of ``start -> end`` (``normal`` is the left normal).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lfcs.geometry import segment_lengths, segment_normals
from lfcs.mapping.plan import Plan
from lfcs.mapping.regions import (DEFAULT_MAX_SOLID_AREA, DEFAULT_MAX_WALL_THICKNESS,
                                  classify_regions, polygon_regions, region_sides)
from lfcs.mapping.regions import FREE as _FREE
from lfcs.mapping.regions import SEEDED as _SEEDED
from lfcs.mapping.topology import candidate_pairs, category_codes, split_segments, vertex_ids

__all__ = ["Faces", "OrientationReport", "RULES", "orient_plan", "height_bands",
           "DEFAULT_MAX_WALL_THICKNESS", "DEFAULT_MAX_SOLID_AREA", "DEFAULT_MAX_PAIR_GAP"]

#: Default largest gap of an unclosed double line taken as a wall, metres.
DEFAULT_MAX_PAIR_GAP = 0.6
#: Names of the orientation rules, in report order.
RULES = ("given", "solid-boundary", "seed", "parallel-pair", "two-sided")
_NONE, _LEFT, _RIGHT, _BOTH = 0, 1, 2, 3


@dataclass(frozen=True)
class Faces:
    """Oriented faces, free space on the left of ``start -> end``.

    Attributes
    ----------
    start, end, normal : ndarray, shape (F, 2)
        Metres; ``normal`` is the unit left normal (towards free space).
    parent : ndarray of int, shape (F,)
        Index of the plan segment each face comes from.
    z : ndarray, shape (F, 2)
        Height interval, metres.
    two_sided : ndarray of bool, shape (F,)
    rule : ndarray of str, shape (F,)
        One of :data:`RULES`.
    """

    start: np.ndarray
    end: np.ndarray
    normal: np.ndarray
    parent: np.ndarray
    z: np.ndarray
    two_sided: np.ndarray
    rule: np.ndarray

    def __len__(self) -> int:
        return int(self.parent.shape[0])


@dataclass(frozen=True)
class OrientationReport:
    """How the faces were oriented.

    Attributes
    ----------
    faces : dict
        Rule name -> number of faces.
    lengths : dict
        Rule name -> total face length, metres.
    inside_solid : int
        Segment pieces with solid on both sides (no face).
    regions : dict
        Region kind (``free``, ``seeded``, ``thin``, ``small``) -> count,
        summed over height bands.
    bands : int
        Height bands oriented separately.
    one_sided_length : float
        Length of the faces that are not ``two_sided``, metres.
    """

    faces: dict
    lengths: dict
    inside_solid: int
    regions: dict = field(default_factory=dict)
    bands: int = 0
    one_sided_length: float = 0.0

    @property
    def one_sided_share(self) -> float:
        """Fraction of face length with a definite free side (not two-sided)."""
        total = sum(self.lengths.values())
        return self.one_sided_length / total if total else 0.0

    def share(self, *rules: str) -> float:
        """Fraction of face length oriented by ``rules`` (0 when no faces)."""
        total = sum(self.lengths.values())
        return sum(self.lengths.get(r, 0.0) for r in rules) / total if total else 0.0


def _side_kinds(pieces, regions, kinds, vertices=None):
    """Region kind left and right of each piece (exterior: free)."""
    kinds = np.asarray(kinds, int)
    left, right = region_sides(pieces, regions, vertices)
    as_kind = lambda r: np.where(r >= 0, kinds[np.maximum(r, 0)] if len(kinds) else _FREE, _FREE)
    return as_kind(left), as_kind(right)


def _piece_results(left_kind, right_kind):
    """State (none/left/right/both) and rule code per piece."""
    lf, rf = left_kind <= _SEEDED, right_kind <= _SEEDED
    state = np.where(lf & rf, _BOTH, np.where(lf, _LEFT, np.where(rf, _RIGHT, _NONE)))
    seeded = np.where(lf, left_kind, right_kind) == _SEEDED
    rule = np.where(state == _BOTH, 3, np.where(seeded, 2, 1))
    return state, np.where(state == _NONE, 0, rule)


def _parallel_pairs(pieces, state, rule, max_gap, min_overlap=0.5, max_angle=0.035):
    """Unclosed double lines: two-sided pieces at least ``max_gap / 2`` long with
    a parallel two-sided partner closer than ``max_gap`` (metres) overlapping
    at least ``min_overlap`` of their length bound a thin solid on the
    partner's side (rule code 4)."""
    piece_length = segment_lengths(pieces[:, 0], pieces[:, 1])
    # walls: longer than thick
    both = np.flatnonzero((state == _BOTH) & (piece_length >= 0.5 * max_gap))
    if len(both) < 2 or max_gap <= 0:
        return state, rule
    cand = pieces[both]
    i, j = candidate_pairs(cand, max_gap)
    p, d = cand[i, 0], cand[i, 1] - cand[i, 0]
    length = piece_length[both[i]]
    u = d / length[:, None]
    e = cand[j, 1] - cand[j, 0]
    sin = np.abs(u[:, 0] * e[:, 1] - u[:, 1] * e[:, 0]) / np.hypot(e[:, 0], e[:, 1])
    off = np.einsum("ij,ij->i", cand[j].mean(axis=1) - p, np.stack([-u[:, 1], u[:, 0]], 1))
    ta = np.einsum("ij,ij->i", cand[j, 0] - p, u)
    tb = np.einsum("ij,ij->i", cand[j, 1] - p, u)
    overlap = np.minimum(np.maximum(ta, tb), length) - np.maximum(np.minimum(ta, tb), 0.0)
    pair = ((sin <= np.sin(max_angle)) & (np.abs(off) <= max_gap) & (np.abs(off) > 1e-6)
            & (overlap >= min_overlap * length))
    left = np.zeros(len(both), bool)
    right = np.zeros(len(both), bool)
    left[i[pair & (off > 0)]] = True
    right[i[pair & (off < 0)]] = True
    state, rule = state.copy(), rule.copy()
    new = np.where(left & right, _NONE, np.where(left, _RIGHT, np.where(right, _LEFT, _BOTH)))
    changed = new != _BOTH
    state[both[changed]] = new[changed]
    rule[both[changed]] = np.where(new[changed] == _NONE, 0, 4)
    return state, rule


def height_bands(z):
    """Height bands in which the set of existing segments is constant.

    Parameters
    ----------
    z : ndarray, shape (N, 2)
        Height intervals, metres (``+-inf`` unbounded).

    Returns
    -------
    list of (lo, hi, active)
        Band limits (metres) and the bool mask (N,) of segments existing in
        the whole band, in increasing height; a segment of zero height
        ``[h, h]`` gets the band ``(h, h)``; bands with no segment are left out.
    """
    z = np.asarray(z, float).reshape(-1, 2)
    cuts = np.unique(z[np.isfinite(z)])
    flat = set(z[z[:, 0] == z[:, 1], 0].tolist())  # zero-height segments: a band [h, h]
    edges = np.concatenate([[-np.inf], cuts, [np.inf]])
    spans = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        if lo in flat:
            spans.append((lo, lo))
        spans.append((lo, hi))
    bands = []
    for lo, hi in spans:
        active = (z[:, 0] <= lo) & (z[:, 1] >= hi)
        if bands and bands[-1][1] == lo and np.array_equal(bands[-1][2], active):
            bands[-1] = (bands[-1][0], hi, active)
        elif active.any():
            bands.append((lo, hi, active))
    return bands


def _orient_bands(seg, z, auto, group, seeds, params):
    """Per band and region group: (band, piece, state, rule) of every active auto piece."""
    all_pieces, all_parent = split_segments(seg, params["node_tolerance"])
    all_ids, unique = vertex_ids(all_pieces.reshape(-1, 2))
    all_ids = all_ids.reshape(-1, 2)
    mine_all = auto[all_parent]
    pieces, parent, ids = all_pieces[mine_all], all_parent[mine_all], all_ids[mine_all]
    bands = height_bands(z)
    rows, region_counts = [], np.zeros(4, int)
    for b, (_, _, active) in enumerate(bands):
        for g in np.unique(group[active & auto]):
            members = active & (group == g)
            mine = members[parent]
            sel = members[all_parent]
            regions = polygon_regions(all_pieces[sel], all_ids[sel])
            kinds = classify_regions(regions, seeds,
                                     max_wall_thickness=params["max_wall_thickness"],
                                     max_solid_area=params["max_solid_area"])
            region_counts += np.bincount(kinds, minlength=4)
            left, right = _side_kinds(pieces[mine], regions, kinds, (ids[mine], unique))
            state, rule = _piece_results(left, right)
            state, rule = _parallel_pairs(pieces[mine], state, rule, params["max_pair_gap"])
            idx = np.flatnonzero(mine)
            rows.append(np.column_stack([np.full(len(idx), b), idx, state, rule]))
    rows = np.concatenate(rows) if rows else np.zeros((0, 4), int)
    return pieces, parent, bands, rows, region_counts


def _join(pieces, parent, bands, rows):
    """Join results over consecutive bands, then consecutive pieces of a segment.

    Returns (start, end, parent, zlo, zhi, state, rule) per joined run.
    """
    if not len(rows):
        empty = np.zeros(0, int)
        return (np.zeros((0, 2)), np.zeros((0, 2)), empty, np.zeros(0), np.zeros(0), empty, empty)
    band, piece, key = rows[:, 0], rows[:, 1], rows[:, 2] * 8 + rows[:, 3]
    order = np.lexsort((band, piece))
    band, piece, key = band[order], piece[order], key[order]
    new = np.r_[True, (piece[1:] != piece[:-1]) | (key[1:] != key[:-1])
                | (band[1:] != band[:-1] + 1)]
    run = np.cumsum(new) - 1
    first, last = np.flatnonzero(new), np.r_[np.flatnonzero(new)[1:] - 1, len(new) - 1]
    lo = np.array([b[0] for b in bands])[band[first]]
    hi = np.array([b[1] for b in bands])[band[last]]
    rp, rk = piece[first], key[first]
    order = np.lexsort((rp, rk, hi, lo, parent[rp]))
    rp, rk, lo, hi = rp[order], rk[order], lo[order], hi[order]
    new = np.r_[True, (parent[rp][1:] != parent[rp][:-1]) | (rk[1:] != rk[:-1])
                | (lo[1:] != lo[:-1]) | (hi[1:] != hi[:-1]) | (rp[1:] != rp[:-1] + 1)]
    first = np.flatnonzero(new)
    last = np.r_[first[1:] - 1, len(new) - 1]
    del run
    return (pieces[rp[first], 0], pieces[rp[last], 1], parent[rp[first]], lo[first],
            hi[first], rk[first] // 8, rk[first] % 8)


#: Rule name per rule code (:func:`_piece_results`, :func:`_parallel_pairs`; 5: given).
_RULE_NAMES = ("", "solid-boundary", "seed", "two-sided", "parallel-pair", "given")
_GIVEN_RULE = 5


def _rule_names(codes) -> np.ndarray:
    """Rule names of rule ``codes``, as ``astype(str)`` of the names would give them
    (fixed width of the longest name present), without per-face conversion."""
    codes = np.asarray(codes, int)
    present = np.flatnonzero(np.bincount(codes, minlength=len(_RULE_NAMES)))
    width = max([len(_RULE_NAMES[k]) for k in present] + [1])
    return np.array(_RULE_NAMES, dtype=f"<U{width}")[codes]


def _faces_from_runs(start, end, parent, zlo, zhi, state, rule):
    """Expand runs into faces with free space on the left (rule codes, not names)."""
    keep = state != _NONE
    start, end, parent, zlo, zhi, state, rule = (a[keep] for a in
                                                 (start, end, parent, zlo, zhi, state, rule))
    both = state == _BOTH
    left = (state == _LEFT) | both
    right = (state == _RIGHT) | both
    s = np.concatenate([start[left], end[right]])
    e = np.concatenate([end[left], start[right]])
    z = np.column_stack([np.concatenate([zlo[left], zlo[right]]),
                         np.concatenate([zhi[left], zhi[right]])])
    return (s, e, np.concatenate([parent[left], parent[right]]), z,
            np.concatenate([both[left], both[right]]),
            np.concatenate([rule[left], rule[right]]))


def _given_faces(plan, given):
    faces = np.asarray(plan.faces, dtype=object)
    left = given & ((faces == "left") | (faces == "both"))
    right = given & ((faces == "right") | (faces == "both"))
    seg = plan.segments
    idx = np.concatenate([np.flatnonzero(left), np.flatnonzero(right)])
    s = np.concatenate([seg[left, 0], seg[right, 1]])
    e = np.concatenate([seg[left, 1], seg[right, 0]])
    both = (faces == "both")[idx]
    return s, e, idx, plan.z[idx], both, np.full(len(idx), _GIVEN_RULE)


def orient_plan(plan: Plan, seeds=None, *, max_wall_thickness: float = DEFAULT_MAX_WALL_THICKNESS,
                max_solid_area: float = DEFAULT_MAX_SOLID_AREA, node_tolerance: float = 0.005,
                scope: str = "layer",
                max_pair_gap: float = DEFAULT_MAX_PAIR_GAP):
    """Oriented faces of a (cleaned) plan; see the module docstring for the rule.

    Parameters
    ----------
    plan : Plan
        Non-degenerate segments in metres.
    seeds : array_like, shape (S, 2), optional
        Free-space points, metres, added to ``plan.seeds``.
    max_wall_thickness : float
        Thin-solid limit (inscribed diameter), metres.
    max_solid_area : float
        Small-solid limit, square metres.
    node_tolerance : float
        An endpoint this close to a segment splits it, metres.
    max_pair_gap : float
        Two-sided pieces with a parallel two-sided partner closer than this
        (an unclosed double-line wall) face away from it, metres (0: off).
    scope : {"layer", "all"}
        Polygonize each layer's outlines on their own (default: clutter on
        other layers, such as a floor-tile grid, cannot turn a room into
        solid cells) or all layers together (a wall's poche may then be
        closed by a window drawn on another layer, and furniture against a
        wall hides that face at the furniture's heights).

    Returns
    -------
    faces : Faces
    report : OrientationReport
    """
    if scope not in ("layer", "all"):
        raise ValueError(f"scope must be 'layer' or 'all', not {scope!r}")
    seeds = np.concatenate([np.asarray(plan.seeds, float).reshape(-1, 2),
                            np.asarray(seeds if seeds is not None else [], float).reshape(-1, 2)])
    auto = np.asarray(plan.faces, dtype=object) == "auto"
    parts = [_given_faces(plan, ~auto)]
    inside, regions, n_bands = 0, np.zeros(4, int), 0
    if auto.any():
        params = {"max_wall_thickness": max_wall_thickness, "max_solid_area": max_solid_area,
                  "max_pair_gap": max_pair_gap,
                  "node_tolerance": node_tolerance}
        group = category_codes(plan.layer)[0] if scope == "layer" else np.zeros(len(plan), int)
        pieces, parent, bands, rows, regions = _orient_bands(plan.segments, plan.z, auto,
                                                             group, seeds, params)
        n_bands = len(bands)
        runs = _join(pieces, parent, bands, rows)
        inside = int(np.count_nonzero(runs[5] == _NONE))
        parts.append(_faces_from_runs(*runs))
    s, e, parent, z, two, rule = (np.concatenate(x) for x in zip(*parts))
    s, e = s.reshape(-1, 2), e.reshape(-1, 2)
    faces = Faces(s, e, segment_normals(s, e) if len(s) else np.zeros((0, 2)),
                  parent.astype(int), z.reshape(-1, 2), two.astype(bool), _rule_names(rule))
    return faces, _report(faces, inside, regions, n_bands)


def _report(faces, inside, regions, n_bands):
    length = np.hypot(*(faces.end - faces.start).T) if len(faces) else np.zeros(0)
    counts = {r: int(np.count_nonzero(faces.rule == r)) for r in RULES}
    lengths = {r: float(length[faces.rule == r].sum()) for r in RULES}
    kinds = dict(zip(("free", "seeded", "thin", "small"), (int(v) for v in regions)))
    one_sided = float(length[~faces.two_sided].sum())
    return OrientationReport(counts, lengths, inside, kinds, n_bands, one_sided)
