"""Merging the faces that came to describe one wall (pure, indexed by orientation).

The faces are taken in order of decreasing observation count (stable); each
joins the first already kept face (in the order they were kept) that

* is within ``angle_tolerance`` of its orientation (oriented),
* passes within ``distance_tolerance`` of both its extent's endpoints, and
* overlaps its extent, a gap up to ``gap_tolerance``,

and extends that face's extent by its own (projected on the kept face's
line); otherwise it is kept itself.  The kept faces are indexed in
orientation buckets wider than ``angle_tolerance``, so a face is tested,
vectorised, only against the kept faces of its bucket and the two next to
it: the same result as testing every kept face, in ``O(F · F_bucket)`` numpy
work instead of ``O(F²)`` scalar Python.
"""

from __future__ import annotations

import math

import numpy as np

from lfcs.geometry import angle_diff, project_on_line, signed_distance

__all__ = ["merge_faces", "face_points", "faces_not_in"]


def face_points(rho, alpha, lo, hi) -> np.ndarray:
    """Points (..., 2, 2) at positions ``lo`` and ``hi`` along oriented lines (metres)."""
    rho, alpha = np.asarray(rho, float), np.asarray(alpha, float)
    u = np.stack([np.cos(alpha), np.sin(alpha)], -1)
    v = np.stack([-u[..., 1], u[..., 0]], -1)
    foot = rho[..., None] * u
    return np.stack([foot + np.asarray(lo, float)[..., None] * v,
                     foot + np.asarray(hi, float)[..., None] * v], -2)


def _bucket(alpha, n_buckets: int):
    """Orientation bucket (int) of angles in ``[-pi, pi)``."""
    return (np.floor((np.asarray(alpha) + math.pi) / (2 * math.pi) * n_buckets)
            .astype(np.int64) % n_buckets)


def merge_faces(face, f_rho, f_alpha, lo, hi, params) -> np.ndarray:
    """Relabel observations so faces describing one wall share a label.

    Parameters
    ----------
    face : ndarray of int, shape (N,)
        Face of each observation, in ``[0, F)``.
    f_rho, f_alpha : ndarray, shape (F,)
        Each face's fused oriented line (metres, radians).
    lo, hi : ndarray, shape (F,)
        Its observed extent along the line, metres (not modified).
    params : MapBuildParams
        ``angle_tolerance``, ``distance_tolerance``, ``gap_tolerance``.

    Returns
    -------
    ndarray of int, shape (N,)
        The kept face each observation belongs to.
    """
    n = f_rho.shape[0]
    if n == 0:
        return face
    counts = np.bincount(face, minlength=n)
    label = np.arange(n)
    n_buckets = max(3, int(2 * math.pi / (params.angle_tolerance * 1.01)))
    buckets: list[list[int]] = [[] for _ in range(n_buckets)]
    kept = np.zeros(n, np.int64)          # kept faces' ids, in the order they were kept
    k_lo, k_hi = np.zeros(n), np.zeros(n)
    n_kept = 0
    ends = face_points(f_rho, f_alpha, lo, hi)
    bucket = _bucket(f_alpha, n_buckets)
    for j in np.argsort(-counts, kind="stable"):
        if counts[j] == 0:
            continue
        b = bucket[j]
        near = buckets[(b - 1) % n_buckets] + buckets[b] + buckets[(b + 1) % n_buckets]
        hit, s = _first_match(np.array(near, np.int64), kept, f_rho, f_alpha, k_lo, k_hi,
                              ends[j], f_alpha[j], params)
        if hit < 0:
            kept[n_kept], k_lo[n_kept], k_hi[n_kept] = j, lo[j], hi[j]
            buckets[b].append(n_kept)
            n_kept += 1
        else:
            label[j] = kept[hit]
            k_lo[hit], k_hi[hit] = min(k_lo[hit], s.min()), max(k_hi[hit], s.max())
    return label[face]


def _first_match(near, kept, f_rho, f_alpha, k_lo, k_hi, ends, alpha, p):
    """The first (in keeping order) of the kept positions ``near`` that face ``ends`` (2, 2)
    merges into, and the projections of ``ends`` on it; ``(-1, None)`` when none."""
    if not near.size:
        return -1, None
    i = kept[near]
    r, a = f_rho[i], f_alpha[i]
    ok = np.abs(angle_diff(a, alpha)) <= p.angle_tolerance
    d = np.abs(signed_distance(ends[:, None, :], r, a))           # (2, C)
    s = project_on_line(ends[:, None, :], r, a)
    gap = np.maximum(s.min(0) - k_hi[near], k_lo[near] - s.max(0))
    ok &= (d.max(0) <= p.distance_tolerance) & (gap <= p.gap_tolerance)
    if not ok.any():
        return -1, None
    c = int(np.argmin(np.where(ok, near, np.iinfo(np.int64).max)))
    return int(near[c]), s[:, c]


def faces_not_in(old, new, params) -> np.ndarray:
    """Mask (F_old,) of the faces of map ``old`` that no face of map ``new`` describes.

    A face of ``new`` describes one of ``old`` by the merge test above: within
    ``angle_tolerance``, both of the old face's endpoints within ``distance_tolerance``
    of its line, overlapping (a gap up to ``gap_tolerance``).
    """
    if not len(new):
        return np.ones(len(old), bool)
    i, j = np.nonzero(np.abs(angle_diff(new.alpha[None, :], old.alpha[:, None]))
                      <= params.angle_tolerance)
    ends = np.stack([old.start[i], old.end[i]])                   # (2, P, 2)
    r, a = new.rho[j], new.alpha[j]
    d = np.abs(signed_distance(ends, r, a)).max(0)
    s = project_on_line(ends, r, a)
    e = project_on_line(np.stack([new.start[j], new.end[j]]), r, a)
    gap = np.maximum(s.min(0) - e.max(0), e.min(0) - s.max(0))
    ok = (d <= params.distance_tolerance) & (gap <= params.gap_tolerance)
    out = np.ones(len(old), bool)
    out[i[ok]] = False
    return out
