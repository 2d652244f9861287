"""Clean-up of plan segments before orientation: degenerate, snapped, merged.

:func:`clean_plan` takes a :class:`~lfcs.mapping.plan.Plan` and returns a cleaned
plan plus a :class:`CleanupReport`:

1. snap endpoints at most ``snap_tolerance`` apart to their cluster's mean
   (exact duplicates merged by one lexsort, the distinct points paired on
   one hashed grid, numpy only); a segment shorter than
   ``min_length`` has its two endpoints joined too, so it collapses to a
   point and its neighbours stay connected (a curve flattened into short
   chords keeps its closed outline);
2. drop the segments now shorter than ``min_length`` (zero-length included);
3. merge collinear segments that overlap or touch and share layer, height
   band, transparency and faces: segments are grouped by their line
   parameters (direction angle modulo pi, offset) with tolerances, then by
   intervals along the line, all with sorted numpy arrays (no Python loop
   over segments).

Directed faces (``"left"``/``"right"``) are made direction-independent
before grouping: a segment is turned to the canonical direction of its line
and its face swapped with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfcs.geometry import angle_diff, segment_lengths
from lfcs.mapping.plan import Plan
from lfcs.mapping.topology import category_codes, snap_endpoints

__all__ = ["CleanupReport", "clean_plan", "merge_collinear", "canonical_direction",
           "DEFAULT_SNAP", "DEFAULT_MIN_LENGTH"]

#: Default endpoint snapping distance, metres.
DEFAULT_SNAP = 0.005
#: Default shortest segment kept, metres.
DEFAULT_MIN_LENGTH = 0.01
_ANGLE_TOL = 1e-3  # radians: collinear when directions differ less
_PER_SEG = ("segments", "layer", "handle", "z", "transparent", "faces", "sigma")


@dataclass(frozen=True)
class CleanupReport:
    """Segment counts through clean-up.

    Attributes
    ----------
    before, after : int
        Segments in and out.
    dropped_short : int
        Zero-length or shorter than ``min_length`` (before and after snapping).
    snapped_endpoints : int
        Endpoints moved by snapping.
    merged : int
        Segments absorbed into a collinear neighbour.
    """

    before: int
    after: int
    dropped_short: int
    snapped_endpoints: int
    merged: int


# half of the 3 x 3 cell stencil: every pair of neighbouring cells once
def canonical_direction(segments):
    """Line direction angle modulo pi and a flip flag per segment.

    Parameters
    ----------
    segments : ndarray, shape (N, 2, 2)

    Returns
    -------
    theta : ndarray, shape (N,)
        Direction of the canonical orientation, radians in
        ``[-tol, pi - tol)`` (``tol`` = 1e-3 rad) so near-horizontal lines
        do not split across the wrap.
    flip : ndarray of bool, shape (N,)
        The segment runs against the canonical direction.
    """
    d = segments[:, 1] - segments[:, 0]
    raw = np.arctan2(d[:, 1], d[:, 0])
    theta = np.mod(raw, np.pi)
    theta = np.where(theta >= np.pi - _ANGLE_TOL, theta - np.pi, theta)
    flip = np.abs(angle_diff(raw, theta)) > np.pi / 2
    return theta, flip


def _canonical(plan: Plan):
    """Segments turned to their canonical direction, faces swapped with them."""
    theta, flip = canonical_direction(plan.segments)
    seg = np.where(flip[:, None, None], plan.segments[:, ::-1], plan.segments)
    faces = np.asarray(plan.faces, dtype=object)
    left, right = faces == "left", faces == "right"
    faces = np.where(flip & left, "right", np.where(flip & right, "left", faces)).astype(object)
    return seg, faces, theta


def _chain_clusters(keys, values, tol):
    """Cluster ids of rows sorted by (keys, values): new id where a key changes
    or consecutive values differ by more than ``tol``."""
    new = np.ones(len(values), bool)
    if len(values) > 1:
        new[1:] = (np.diff(keys) != 0) | (np.diff(values) > tol)
    return np.cumsum(new) - 1


def _attribute_groups(plan: Plan, faces) -> np.ndarray:
    """Integer id of (layer, z band, transparent, faces) per segment."""
    group = np.zeros(len(plan), np.int64)
    columns = [category_codes(plan.layer), category_codes(faces)]
    for column in (plan.z[:, 0], plan.z[:, 1]):
        names, inverse = np.unique(column, return_inverse=True)
        columns.append((inverse.ravel(), len(names)))
    columns.append((np.asarray(plan.transparent, bool).astype(np.int64), 2))
    for codes, k in columns:
        group = group * k + codes
    return np.unique(group, return_inverse=True)[1].ravel()


def merge_collinear(plan: Plan, *, offset_tol: float = 1e-3, touch_tol: float = 1e-3):
    """Merge collinear overlapping or touching segments with equal attributes.

    Parameters
    ----------
    plan : Plan
    offset_tol : float
        Lines whose offsets differ less are the same line, metres.
    touch_tol : float
        Gaps along a line up to this are closed, metres.

    Returns
    -------
    merged : Plan
        Canonically directed segments; each merged run keeps the handle and
        sigma of its longest member.
    absorbed : int
        Segments removed by merging.
    """
    n = len(plan)
    if n == 0:
        return plan, 0
    seg, faces, theta = _canonical(plan)
    d = np.stack([np.cos(theta), np.sin(theta)], 1)
    normal = np.stack([-d[:, 1], d[:, 0]], 1)
    offset = np.einsum("ij,ij->i", seg[:, 0], normal)
    group = _attribute_groups(plan, faces)
    order = np.lexsort((theta, group))
    line = np.empty(n, int)
    line[order] = _chain_clusters(group[order], theta[order], _ANGLE_TOL)
    order = np.lexsort((offset, line))
    line2 = np.empty(n, int)
    line2[order] = _chain_clusters(line[order], offset[order], offset_tol)
    t0 = np.einsum("ij,ij->i", seg[:, 0], d)
    t1 = np.einsum("ij,ij->i", seg[:, 1], d)
    run = _interval_runs(line2, t0, t1, touch_tol)
    return _build_runs(plan, seg, faces, run, t0, t1, theta, offset), n - (int(run.max()) + 1)


def _interval_runs(line, t0, t1, tol):
    """Run id per segment: overlapping/touching intervals of the same line."""
    order = np.lexsort((t0, line))
    span = float(np.max(np.abs(np.concatenate([t0, t1])))) * 2 + 10 * tol + 1.0
    shift = line[order] * span
    reach = np.maximum.accumulate(t1[order] + shift)
    new = np.ones(len(order), bool)
    new[1:] = (line[order][1:] != line[order][:-1]) | (t0[order][1:] + shift[1:] > reach[:-1] + tol)
    run = np.empty(len(order), int)
    run[order] = np.cumsum(new) - 1
    return run


def _build_runs(plan, seg, faces, run, t0, t1, theta, offset):
    """One segment per run along the length-weighted mean line of its members."""
    k = int(run.max()) + 1
    length = t1 - t0
    w = np.bincount(run, length, k)
    mean_theta = np.bincount(run, theta * length, k) / w
    mean_offset = np.bincount(run, offset * length, k) / w
    lo = np.full(k, np.inf)
    hi = np.full(k, -np.inf)
    np.minimum.at(lo, run, t0)
    np.maximum.at(hi, run, t1)
    d = np.stack([np.cos(mean_theta), np.sin(mean_theta)], 1)
    nrm = np.stack([-d[:, 1], d[:, 0]], 1)
    # the along-coordinate of each member is close to the mean line's (tiny angle change)
    start = nrm * mean_offset[:, None] + d * lo[:, None]
    end = nrm * mean_offset[:, None] + d * hi[:, None]
    order = np.lexsort((-length, run))
    first = order[np.r_[True, run[order][1:] != run[order][:-1]]]  # longest member per run
    alone = np.bincount(run, minlength=k) == 1
    start[alone], end[alone] = seg[first[alone], 0], seg[first[alone], 1]  # exactly as drawn
    drawn = np.argsort(first, kind="stable")  # runs in drawing order of their longest member
    first = first[drawn]
    attrs = {name: getattr(plan, name)[first] for name in _PER_SEG[1:]}
    attrs["faces"] = np.asarray(faces, dtype=object)[first]
    return Plan(segments=np.stack([start[drawn], end[drawn]], 1), **attrs,
                **{k2: getattr(plan, k2) for k2 in ("units", "units_source", "scale", "counts",
                                                    "layers", "seeds", "source")})


def clean_plan(plan: Plan, *, snap_tolerance: float = DEFAULT_SNAP,
               min_length: float = DEFAULT_MIN_LENGTH, offset_tol: float = 1e-3):
    """Drop degenerate segments, snap endpoints, merge collinear runs.

    Parameters
    ----------
    plan : Plan
        Finite segments in metres.
    snap_tolerance : float
        Endpoints closer than this are snapped together, metres.
    min_length : float
        Shorter segments are dropped, metres.
    offset_tol : float
        Collinearity tolerance across the line and along it (gaps), metres.

    Returns
    -------
    cleaned : Plan
    report : CleanupReport
    """
    before = len(plan)
    short = segment_lengths(plan.segments[:, 0], plan.segments[:, 1]) < min_length
    snapped, moved = snap_endpoints(plan.segments, snap_tolerance, collapse=short)
    keep = (segment_lengths(snapped[:, 0], snapped[:, 1]) >= max(min_length, 1e-12))
    dropped = int((~keep).sum())
    plan = plan.select(keep)  # one copy of the attributes, then the snapped geometry
    plan.segments = snapped[keep]
    merged, absorbed = merge_collinear(plan, offset_tol=offset_tol, touch_tol=offset_tol)
    return merged, CleanupReport(before, len(merged), dropped, moved, absorbed)
