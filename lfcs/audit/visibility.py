"""Exact visibility of map lines from audit cells: an angular sweep with occlusion.

For a cell (sensor position) and the faces of the scanning plane, the visible
part of each face is found *exactly in angle*:

1. **Occluders** are the opaque faces (``LineMap.at_height`` is applied by the
   caller).  Transparent faces (glass) are seen through and do **not return**
   the beam: they neither occlude nor count as seen.  Faces are split where
   they cross each other (noding), so that within an elementary angular
   interval the depth order of the faces does not change.
2. Every occluder is clipped to the sensor's range disk and turned into an
   angular interval; intervals crossing the bearing ``+-pi`` are split.
3. The sorted interval endpoints cut the circle into **elementary intervals**;
   in each one the set of faces crossing the rays is constant and, the faces
   not crossing inside it, so is their depth order: the nearest face at the
   interval's middle ray is the nearest on the whole interval.
4. A face is **seen** where it is the nearest and the cell lies on its free
   side (``rho_f > 0`` of :func:`lfcs.geometry.lines_to_frame`, here computed
   for many cells at once as ``(start - cell) . u(alpha)``).
   With ``occlusion="all"`` the back sides of faces occlude too (a wall is
   opaque from both sides) -- except faces marked ``two_sided``, whose twin
   face on the same segment occludes in their place; ``"front"`` lets only
   front faces occlude, which is exact for maps whose solids are closed
   outlines and about twice as fast.
5. Consecutive elementary intervals won by the same map line are merged into
   one **visible portion** (also across ``+-pi``).

Cells are processed in spatial blocks that share one candidate set: the
pieces within ``max_range`` of the block's bounding box, found by a spatial
index (:mod:`lfcs.audit.faceindex`; ``index="all"`` is the unindexed
reference), so that each block is one set of dense numpy arrays whose size
depends on the faces around the block, not on the plan: blocks are at most
``max_range / 2`` wide, and a block with many candidates is swept in slices
of cells (:data:`BLOCK_ENTRIES` cell-piece pairs each), which bounds memory.
Everything per cell is computed from differences ``piece - cell`` (the
distance ``rho_f`` too, not from the plan-frame ``rho``), so a plan far from
its coordinate origin loses no precision.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from lfcs.audit.faceindex import make_index
from lfcs.audit.sweep import merge_intervals, nearest_per_interval, sorted_events
from lfcs.geometry import angle_diff
from lfcs.linemap import LineMap

__all__ = ["Pieces", "VisiblePortions", "occluder_pieces", "cell_blocks", "block_portions",
           "visible_portions", "angular_intervals", "OCCLUSION", "BLOCK_ENTRIES"]

#: Policies of which faces occlude.
OCCLUSION = ("all", "front")

_FACE_EPS = 1e-9     # metres: a cell this close to a face's line sees neither side
_SPLIT_EPS = 1e-9    # segment parameter: splits closer to an end are ignored

#: Cell-piece pairs swept at once (the size of the dense per-block arrays).
BLOCK_ENTRIES = 1 << 17


@dataclass(frozen=True)
class Pieces:
    """Opaque faces split at their mutual crossings.

    Attributes
    ----------
    start, end : ndarray, shape (M, 2)
        Piece endpoints, metres.
    parent : ndarray of int, shape (M,)
        Index of the map line each piece belongs to.
    rho, alpha : ndarray, shape (M,)
        The parent's oriented line, metres and radians.
    twinned : ndarray of bool, shape (M,)
        The parent is one face of a wall drawn as a single line
        (``LineMap.two_sided``): its back side is the twin's front side, so
        it never needs to occlude from behind.
    """

    start: np.ndarray
    end: np.ndarray
    parent: np.ndarray
    rho: np.ndarray
    alpha: np.ndarray
    twinned: np.ndarray

    def __len__(self) -> int:
        return int(self.parent.shape[0])

    def take(self, index) -> "Pieces":
        """The pieces at ``index``."""
        return Pieces(self.start[index], self.end[index], self.parent[index],
                      self.rho[index], self.alpha[index], self.twinned[index])


@dataclass(frozen=True)
class VisiblePortions:
    """The visible portions of map lines from each cell.

    Bearings are in the map-aligned frame at the cell, radians;
    ``phi_start`` is in ``[-pi, pi)`` and ``phi_end`` in
    ``(phi_start, phi_start + pi)`` (it may exceed ``pi``).

    Attributes
    ----------
    cell, line : ndarray of int, shape (P,)
        Cell index and map line index of each portion.
    phi_start, phi_end : ndarray, shape (P,)
        Angular extent, radians.
    rho_f : ndarray, shape (P,)
        Distance from the cell to the line (``> 0``), metres.
    alpha : ndarray, shape (P,)
        Map-frame angle of the line, radians.
    """

    cell: np.ndarray
    line: np.ndarray
    phi_start: np.ndarray
    phi_end: np.ndarray
    rho_f: np.ndarray
    alpha: np.ndarray

    def __len__(self) -> int:
        return int(self.cell.shape[0])

    def endpoints(self, cells):
        """Map-frame endpoints of each portion, two arrays of shape (P, 2), metres."""
        origin = np.asarray(cells, float)[self.cell]
        out = []
        for phi in (self.phi_start, self.phi_end):
            depth = self.rho_f / np.cos(phi - self.alpha)
            out.append(origin + depth[:, None] * np.stack([np.cos(phi), np.sin(phi)], -1))
        return out[0], out[1]

    def take(self, index) -> "VisiblePortions":
        """The portions at ``index``."""
        return VisiblePortions(*(getattr(self, k)[index] for k in _PORTION_FIELDS))

    @classmethod
    def concatenate(cls, parts) -> "VisiblePortions":
        """Join portions of several blocks (cell indices already global)."""
        parts = list(parts)
        if not parts:
            return cls(*(np.zeros(0, int if k in ("cell", "line") else float)
                         for k in _PORTION_FIELDS))
        return cls(*(np.concatenate([getattr(p, k) for p in parts]) for k in _PORTION_FIELDS))


_PORTION_FIELDS = ("cell", "line", "phi_start", "phi_end", "rho_f", "alpha")


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _split_parameters(start, end):
    """Parameters in (0, 1) where each segment meets another one: (index, t)."""
    geoms = shapely.linestrings(np.stack([start, end], axis=1))
    i, j = shapely.STRtree(geoms).query(geoms, predicate="intersects")
    keep = i != j
    i, j = i[keep], j[keep]
    p, r = start[i], end[i] - start[i]
    q, s = start[j], end[j] - start[j]
    rxs, qp = _cross(r, s), q - p
    crossing = np.abs(rxs) > 1e-12 * np.hypot(*r.T) * np.hypot(*s.T)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_cross = np.where(crossing, _cross(qp, s) / rxs, np.nan)
    rr = np.einsum("ij,ij->i", r, r)
    t_q0 = np.einsum("ij,ij->i", qp, r) / rr
    t_q1 = np.einsum("ij,ij->i", qp + s, r) / rr
    idx = np.concatenate([i, i[~crossing], i[~crossing]])
    t = np.concatenate([t_cross, t_q0[~crossing], t_q1[~crossing]])
    ok = (t > _SPLIT_EPS) & (t < 1 - _SPLIT_EPS)
    return idx[ok], t[ok]


def occluder_pieces(linemap: LineMap) -> Pieces:
    """The opaque faces of ``linemap`` split at their crossings (noding).

    Parameters
    ----------
    linemap : LineMap
        Faces of one scanning plane (apply ``at_height`` first).

    Returns
    -------
    Pieces
    """
    opaque = np.flatnonzero(~linemap.transparent)
    start, end = linemap.start[opaque], linemap.end[opaque]
    if opaque.size == 0:
        return Pieces(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0, int),
                      np.zeros(0), np.zeros(0), np.zeros(0, bool))
    idx, t = _split_parameters(start, end)
    n = opaque.size
    idx = np.concatenate([np.arange(n), np.arange(n), idx])
    t = np.concatenate([np.zeros(n), np.ones(n), t])
    order = np.lexsort((t, idx))
    idx, t = idx[order], t[order]
    same = (idx[1:] == idx[:-1]) & (t[1:] - t[:-1] > _SPLIT_EPS)
    a, b = np.flatnonzero(same), np.flatnonzero(same) + 1
    seg = idx[a]
    d = end[seg] - start[seg]
    p0 = np.where(t[a, None] == 0.0, start[seg], start[seg] + t[a, None] * d)
    p1 = np.where(t[b, None] == 1.0, end[seg], start[seg] + t[b, None] * d)
    parent = opaque[seg]
    return Pieces(p0, p1, parent, linemap.rho[parent], linemap.alpha[parent],
                  linemap.two_sided[parent])


def _pitch(cells) -> float:
    """Grid pitch of the cells: the smallest gap between distinct x or y values, metres."""
    gaps = [np.diff(np.unique(cells[:, k])) for k in (0, 1)]
    gaps = np.concatenate(gaps)
    gaps = gaps[gaps > 1e-9]
    return float(gaps.min()) if gaps.size else 1.0


def cell_blocks(cells, pieces: Pieces, max_range: float, *, cells_per_block: int = 128,
                index: str = "strtree"):
    """Group cells into spatial blocks with their candidate pieces.

    Parameters
    ----------
    cells : array_like, shape (C, 2)
        Sensor positions, metres.
    pieces : Pieces
    max_range : float
        Metres.
    cells_per_block : int
        Target block size (square tiles of about that many cells, at most
        ``max_range / 2`` wide).
    index : str
        Kind of face index (:data:`lfcs.audit.faceindex.INDEXES`): ``"all"``
        gives every piece to every block (the unindexed reference).

    Returns
    -------
    list of (cell_index, piece_index)
        Integer arrays; every cell is in exactly one block.
    """
    cells = np.asarray(cells, float).reshape(-1, 2)
    if cells.shape[0] == 0:
        return []
    lo = cells.min(axis=0)
    tile = max(min(_pitch(cells) * np.sqrt(cells_per_block), max_range / 2.0), 1e-6)
    key = np.floor((cells - lo) / tile).astype(np.int64)
    _, block_of = np.unique(key[:, 0] * (key[:, 1].max() + 1) + key[:, 1], return_inverse=True)
    order = np.argsort(block_of, kind="stable")
    bounds = np.searchsorted(block_of[order], np.arange(block_of.max() + 2))
    members = [order[bounds[b]:bounds[b + 1]] for b in range(len(bounds) - 1)]
    members = [m for m in members if m.size]
    lo = np.array([cells[m].min(axis=0) for m in members])
    hi = np.array([cells[m].max(axis=0) for m in members])
    b_idx, p_idx = make_index(index, pieces.start, pieces.end).near_boxes(lo, hi, max_range)
    split = np.searchsorted(b_idx, np.arange(len(members) + 1))
    return [(members[b], p_idx[split[b]:split[b + 1]]) for b in range(len(members))]


def angular_intervals(cells, pieces: Pieces, max_range: float, occlude_back: bool):
    """Per cell and piece: clipped angular interval and the piece's distance.

    Parameters
    ----------
    cells : ndarray, shape (C, 2)
        Metres.
    pieces : Pieces
    max_range : float
        Metres.
    occlude_back : bool
        Back sides count (``occlusion="all"``).

    Returns
    -------
    lo, hi : ndarray, shape (C, M)
        Bearings of the part within range, radians (``lo`` in ``[-pi, pi]``,
        ``hi - lo`` in ``[0, pi]``).
    usable, front : ndarray of bool, shape (C, M)
        The piece occludes; the cell is on its free side.
    rho_f : ndarray, shape (C, M)
        Signed distance of the cell from the piece's line, metres, computed
        from ``start - cell`` (as :func:`lfcs.geometry.signed_distance`, but
        without the plan-frame ``rho``: exact far from the origin).
    """
    rx = pieces.start[None, :, 0] - cells[:, None, 0]
    ry = pieces.start[None, :, 1] - cells[:, None, 1]
    rho_f = rx * np.cos(pieces.alpha) + ry * np.sin(pieces.alpha)
    front = rho_f > _FACE_EPS
    usable = front | ((rho_f < -_FACE_EPS) & occlude_back & ~pieces.twinned[None, :])
    dx, dy = (pieces.end - pieces.start).T
    a = dx * dx + dy * dy
    b = rx * dx + ry * dy
    disc = b * b - a * (rx * rx + ry * ry - max_range**2)
    sq = np.sqrt(np.maximum(disc, 0.0))
    t0 = np.clip((-b - sq) / a, 0.0, 1.0)
    t1 = np.clip((-b + sq) / a, 0.0, 1.0)
    th0 = np.arctan2(ry + t0 * dy, rx + t0 * dx)
    th1 = np.arctan2(ry + t1 * dy, rx + t1 * dx)
    span = angle_diff(th1, th0)
    lo = np.where(span >= 0, th0, th1)
    span = np.abs(span)
    usable &= (disc > 0) & (t1 > t0) & (span > 1e-12)
    return lo, lo + span, usable, front, rho_f


def block_portions(cells, pieces: Pieces, max_range: float, *,
                   occlusion: str = "all") -> VisiblePortions:
    """Visible portions from cells that share a candidate set of pieces.

    Parameters
    ----------
    cells : ndarray, shape (C, 2)
        Metres.
    pieces : Pieces
        Candidates (every piece that can be within range of a cell).
    max_range : float
        Metres.
    occlusion : {"all", "front"}
        Whether back sides of faces occlude (see module notes).

    Returns
    -------
    VisiblePortions
        ``cell`` indexes ``cells``.
    """
    if occlusion not in OCCLUSION:
        raise ValueError(f"occlusion must be one of {OCCLUSION}, not {occlusion!r}")
    cells = np.asarray(cells, float).reshape(-1, 2)
    if len(pieces) == 0 or cells.shape[0] == 0:
        return VisiblePortions.concatenate([])
    step = max(1, BLOCK_ENTRIES // len(pieces))
    if cells.shape[0] <= step:
        return _dense_portions(cells, pieces, max_range, occlusion == "all")
    parts = []
    for first in range(0, cells.shape[0], step):
        part = _dense_portions(cells[first:first + step], pieces, max_range, occlusion == "all")
        parts.append(VisiblePortions(part.cell + first, *(getattr(part, k)
                                                          for k in _PORTION_FIELDS[1:])))
    return VisiblePortions.concatenate(parts)


def _dense_portions(cells, pieces: Pieces, max_range: float, occlude_back: bool):
    """:func:`block_portions` of cells swept together (arrays of shape (C, M))."""
    lo, hi, usable, front, rho_f = angular_intervals(cells, pieces, max_range, occlude_back)
    edges, first_rank, count = sorted_events(lo, hi, usable)
    winner = nearest_per_interval(edges, first_rank, count, rho_f, front, pieces.alpha)
    group = np.flatnonzero(winner >= 0)
    n_ev = edges.shape[1]
    cell, interval, piece = group // n_ev, group % n_ev, winner[group]
    seen = front[cell, piece]
    cell, interval, piece = cell[seen], interval[seen], piece[seen]
    left, right = edges[cell, interval], edges[cell, interval + 1]
    cell, parent, start, end, first = merge_intervals(cell, pieces.parent[piece], left, right)
    piece = piece[first]
    return VisiblePortions(cell, parent, start, end, rho_f[cell, piece], pieces.alpha[piece])


def visible_portions(linemap: LineMap, cells, max_range: float, *, occlusion: str = "all",
                     cells_per_block: int = 128, index: str = "strtree") -> VisiblePortions:
    """Exact visible portions of ``linemap``'s faces from every cell.

    Parameters
    ----------
    linemap : LineMap
        The faces of the scanning plane (``linemap.at_height(h)``).
    cells : array_like, shape (C, 2)
        Sensor positions, metres.
    max_range : float
        Sensor range, metres.
    occlusion : {"all", "front"}
    cells_per_block : int
    index : str
        Kind of face index (see :func:`cell_blocks`).

    Returns
    -------
    VisiblePortions
        Sorted by cell; ``line`` indexes ``linemap``.
    """
    cells = np.asarray(cells, float).reshape(-1, 2)
    pieces = occluder_pieces(linemap)
    parts = []
    for members, cand in cell_blocks(cells, pieces, max_range, cells_per_block=cells_per_block,
                                     index=index):
        part = block_portions(cells[members], pieces.take(cand), max_range, occlusion=occlusion)
        parts.append(VisiblePortions(members[part.cell], *(getattr(part, k)
                                                            for k in _PORTION_FIELDS[1:])))
    out = VisiblePortions.concatenate(parts)
    return out.take(np.argsort(out.cell, kind="stable"))
