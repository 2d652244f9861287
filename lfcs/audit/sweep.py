"""The angular sweep of :mod:`lfcs.audit.visibility`: elementary intervals of
bearing per cell, the nearest occluder in each, and the merge of adjacent
intervals of one line (pure numpy)."""

from __future__ import annotations

import numpy as np

__all__ = ["sorted_events", "nearest_per_interval", "merge_intervals", "FRONT_BIAS", "ANGLE_EPS"]

FRONT_BIAS = 1e-9   # relative depth bias: a front face wins a tie with a back face
ANGLE_EPS = 1e-10   # radians: narrower elementary intervals are rounding slivers



def sorted_events(lo, hi, usable):
    """Slots (split at +-pi), sorted events and each slot's start/end rank."""
    wrap = hi > np.pi
    starts = np.concatenate([lo, np.full_like(lo, -np.pi)], axis=1)
    ends = np.concatenate([np.minimum(hi, np.pi), hi - 2 * np.pi], axis=1)
    valid = np.concatenate([usable, usable & wrap], axis=1)
    starts = np.where(valid, starts, np.inf)
    ends = np.where(valid, ends, np.inf)
    events = np.concatenate([starts, ends], axis=1)
    order = np.argsort(events, axis=1)
    sorted_events = np.take_along_axis(events, order, axis=1)
    rank = np.empty_like(order)
    np.put_along_axis(rank, order, np.broadcast_to(np.arange(order.shape[1]), order.shape), axis=1)
    n_slots = starts.shape[1]
    count = np.where(valid, rank[:, n_slots:] - rank[:, :n_slots], 0).clip(min=0)
    return sorted_events, rank[:, :n_slots], count


def nearest_per_interval(sorted_events, first_rank, count, rho_f, front, alpha):
    """Winner piece (column) of each (cell, elementary interval), -1 if none.

    Pairs (elementary interval, covering piece) are enumerated flat; each
    pair's depth is the distance along the interval's middle ray to the
    piece's line; a scatter-min keeps the nearest.
    """
    n_cells, n_ev = sorted_events.shape
    n_pieces = rho_f.shape[1]
    left, right = sorted_events[:, :-1], sorted_events[:, 1:]
    with np.errstate(invalid="ignore"):
        width_ok = (right - left > ANGLE_EPS) & np.isfinite(right)
        mid = np.where(width_ok, 0.5 * (left + right), 0.0)
    width_ok = np.concatenate([width_ok, np.zeros((n_cells, 1), bool)], axis=1).ravel()
    mid = np.concatenate([mid, np.zeros((n_cells, 1))], axis=1).ravel()
    cos_mid, sin_mid = np.cos(mid), np.sin(mid)
    flat = count.ravel()
    has = np.flatnonzero(flat)
    flat = flat[has]
    cell = has // count.shape[1]
    column = cell * n_pieces + has % count.shape[1] % n_pieces
    base = cell * n_ev + first_rank.ravel()[has] - (np.cumsum(flat) - flat)
    group = np.arange(int(flat.sum())) + np.repeat(base, flat)
    column = np.repeat(column, flat)
    piece = column % n_pieces
    scaled = (rho_f * np.where(front, 1.0, 1.0 + FRONT_BIAS)).ravel()
    with np.errstate(invalid="ignore", divide="ignore"):
        depth = scaled[column] / (cos_mid[group] * np.cos(alpha)[piece]
                                  + sin_mid[group] * np.sin(alpha)[piece])
    ok = width_ok[group] & np.isfinite(depth)
    group, piece, depth = group[ok], piece[ok], depth[ok]
    nearest = np.full(n_cells * n_ev, np.inf)
    np.minimum.at(nearest, group, depth)
    winner = np.full(n_cells * n_ev, -1)
    is_min = depth == nearest[group]
    winner[group[is_min]] = piece[is_min]
    return winner


def merge_intervals(cell, parent, left, right):
    """Merge runs of contiguous intervals of one line; also across +-pi."""
    if cell.size == 0:
        return cell, parent, left, right, np.zeros(0, np.int64)
    new = np.ones(cell.size, bool)
    new[1:] = ((cell[1:] != cell[:-1]) | (parent[1:] != parent[:-1])
               | (left[1:] - right[:-1] > ANGLE_EPS))
    first = np.flatnonzero(new)
    last = np.r_[first[1:], cell.size] - 1
    cell, parent, start, end = cell[first], parent[first], left[first], right[last]
    if cell.size:
        head = np.flatnonzero(np.r_[True, cell[1:] != cell[:-1]])
        tail = np.r_[head[1:], cell.size] - 1
        join = ((head != tail) & (start[head] <= -np.pi + ANGLE_EPS)
                & (end[tail] >= np.pi - ANGLE_EPS)
                & (parent[head] == parent[tail]))
        end[tail[join]] = end[head[join]] + 2 * np.pi
        keep = np.ones(cell.size, bool)
        keep[head[join]] = False
        return cell[keep], parent[keep], start[keep], end[keep], first[keep]
    return cell, parent, start, end, first
