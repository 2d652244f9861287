"""Spatial indexes of the occluding faces: which faces a block of cells can see.

An audit's cells are processed in spatial blocks
(:func:`lfcs.audit.visibility.cell_blocks`) that share one set of candidate
faces.  A block's candidates are the faces within the sensor's range of the
block's bounding box, so a cell's work depends on the faces around it, not on
the plan's extent or its total number of lines.

:class:`FaceIndex` answers the query with a shapely 2 STR-tree of the faces'
segments and the exact Euclidean distance (the ``dwithin`` predicate: a face
whose nearest point is within range of the box is a candidate, whatever its
direction).  :class:`AllFaces` is the reference: every face is a candidate
of every block -- the unindexed computation, which the indexed one equals
(``tests/test_audit_faceindex.py``).  Both are built in a local frame (the
faces' bounding-box centre subtracted) so that plans far from their
coordinate origin (national grids: 1.2e4 m) are indexed with small numbers.
"""

from __future__ import annotations

import numpy as np
import shapely

__all__ = ["FaceIndex", "AllFaces", "INDEXES", "make_index"]

#: Relative and absolute widening of the query distance (metres): a face at
#: the range limit up to rounding is kept (a candidate too many is harmless).
_WIDEN_REL, _WIDEN_ABS = 1e-9, 1e-9


def _frame_origin(start, end) -> np.ndarray:
    """Centre of the faces' bounding box, metres, shape (2,) (zeros when there are none)."""
    if not len(start):
        return np.zeros(2)
    pts = np.concatenate([start, end])
    return 0.5 * (pts.min(axis=0) + pts.max(axis=0))


class FaceIndex:
    """STR-tree of face segments (shapely 2).

    Parameters
    ----------
    start, end : ndarray, shape (M, 2)
        Segment endpoints, metres.
    """

    name = "strtree"

    def __init__(self, start, end):
        start, end = np.asarray(start, float), np.asarray(end, float)
        self.size = int(start.shape[0])
        self.origin = _frame_origin(start, end)
        segments = np.stack([start - self.origin, end - self.origin], axis=1)
        self._tree = shapely.STRtree(shapely.linestrings(segments)) if self.size else None

    def near_boxes(self, lo, hi, reach: float):
        """Faces within ``reach`` of each box ``[lo[k], hi[k]]``.

        Parameters
        ----------
        lo, hi : ndarray, shape (B, 2)
            Box corners, metres.
        reach : float
            Metres.

        Returns
        -------
        box, face : ndarray of int, shape (K,)
            Pairs sorted by box, then face.
        """
        lo = np.asarray(lo, float).reshape(-1, 2) - self.origin
        hi = np.asarray(hi, float).reshape(-1, 2) - self.origin
        if self._tree is None or not len(lo):
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        pad = _WIDEN_ABS    # a block of one cell (or one row) is still a proper box
        boxes = shapely.box(lo[:, 0] - pad, lo[:, 1] - pad, hi[:, 0] + pad, hi[:, 1] + pad)
        box, face = self._tree.query(boxes, predicate="dwithin",
                                     distance=reach * (1 + _WIDEN_REL) + _WIDEN_ABS)
        order = np.lexsort((face, box))
        return box[order].astype(np.int64), face[order].astype(np.int64)


class AllFaces:
    """The reference index: every face is a candidate of every box (no index).

    Parameters
    ----------
    start, end : ndarray, shape (M, 2)
        Segment endpoints, metres (only their number is used).
    """

    name = "all"

    def __init__(self, start, end):
        self.size = int(np.asarray(start).reshape(-1, 2).shape[0])

    def near_boxes(self, lo, hi, reach: float):
        """Every (box, face) pair, sorted by box then face (see :meth:`FaceIndex.near_boxes`)."""
        n_boxes = int(np.asarray(lo).reshape(-1, 2).shape[0])
        return (np.repeat(np.arange(n_boxes), self.size),
                np.tile(np.arange(self.size), n_boxes))


#: Index kinds by name.
INDEXES = {FaceIndex.name: FaceIndex, AllFaces.name: AllFaces}


def make_index(kind: str, start, end):
    """The index of kind ``kind`` (a key of :data:`INDEXES`) over the segments ``start``-``end``."""
    if kind not in INDEXES:
        raise ValueError(f"index must be one of {sorted(INDEXES)}, not {kind!r}")
    return INDEXES[kind](start, end)
