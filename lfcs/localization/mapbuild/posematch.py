"""Pairing scans of one log with poses from another source (pure).

Two ways: by time (nearest pose stamp within a tolerance after adding a
clock offset) or by identical ranges (a scan copied from one log into
another keeps its ranges exactly, whatever the clocks).
"""

from __future__ import annotations

import numpy as np

__all__ = ["match_by_time", "ranges_key", "match_by_ranges"]


def match_by_time(scan_t, pose_t, offset: float = 0.0, tolerance: float = 0.01,
                  unique: bool = False) -> np.ndarray:
    """Index into ``pose_t`` of the pose of each scan, -1 when none is close enough.

    Parameters
    ----------
    scan_t : array_like, shape (N,)
        Scan stamps, seconds.
    pose_t : array_like, shape (M,)
        Pose stamps, seconds, non-decreasing.
    offset : float
        Added to ``pose_t`` to put it on the scans' clock, seconds.
    tolerance : float
        Largest accepted ``|scan_t - (pose_t + offset)|``, seconds.
    unique : bool
        Give each pose to one scan at most (the closest in time): pairing two
        logs of the same scans, where scans closer than ``tolerance`` exist.

    Returns
    -------
    ndarray of int, shape (N,)
    """
    scan_t = np.asarray(scan_t, float)
    pt = np.asarray(pose_t, float) + float(offset)
    if pt.size == 0:
        return np.full(scan_t.shape, -1, np.int64)
    hi = np.clip(np.searchsorted(pt, scan_t), 1, max(pt.size - 1, 1))
    lo = hi - 1
    if pt.size == 1:
        hi = lo = np.zeros_like(hi)
    best = np.where(np.abs(pt[hi] - scan_t) < np.abs(pt[lo] - scan_t), hi, lo)
    gap = np.abs(pt[best] - scan_t)
    best = np.where(gap <= tolerance, best, -1).astype(np.int64)
    if not unique:
        return best
    # one scan per pose: when several scans are near one pose stamp, the closest keeps it
    order = np.lexsort((gap, best))
    b = best[order]
    dup = np.zeros(b.shape, bool)
    dup[1:] = (b[1:] == b[:-1]) & (b[1:] >= 0)
    best[order[dup]] = -1
    return best


def ranges_key(ranges) -> bytes:
    """A hashable key of a scan's ranges, to the millimetre (non-finite as -1)."""
    r = np.asarray(ranges, float)
    mm = np.where(np.isfinite(r), np.round(r * 1000.0), -1.0)
    return mm.astype(np.int64).tobytes()


def match_by_ranges(scan_keys, pose_keys) -> np.ndarray:
    """Index into ``pose_keys`` of the scan with identical ranges, -1 when none.

    A key that occurs more than once among ``pose_keys`` (a robot standing
    still) matches its first occurrence.
    """
    first: dict = {}
    for i, k in enumerate(pose_keys):
        first.setdefault(k, i)
    return np.array([first.get(k, -1) for k in scan_keys], np.int64)
