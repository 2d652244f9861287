"""Does the declared unit give a plausible building?  (pure, vectorized)

Real floor plans lie about their units: a drawing in centimetres declares
metres, or declares nothing.  :func:`check_units` measures three things on a
:class:`~lfcs.mapping.plan.Plan` (already in metres under the declared unit) and asks
whether they look like a building:

* **extents** -- the bounding box's longer side, 2 m to 1000 m;
* **wall thickness** -- the length-weighted median distance between
  parallel, overlapping segments closer than a tenth of their length (the
  two lines of a wall drawn as a thin solid), 0.05 m to 0.6 m;
* **door width** -- the median radius of door swings (a flattened arc of
  10 to 120 degrees with a straight leaf from its centre to one of its ends),
  0.7 m to 1.2 m.

When the declared unit fails, every candidate unit (:data:`UNITS`) is scored
the same way and the one that passes most (closest to the middle of the
ranges on ties) is named as the likely unit.
"""

from __future__ import annotations

import math

import numpy as np

from lfcs.geometry import angle_diff, segment_lengths
from lfcs.models import StrictModel

__all__ = ["UNITS", "RANGES", "UnitReport", "check_units", "parallel_gaps", "flattened_arcs", "arc_runs",
           "door_swing_radii", "wall_thickness"]

#: Units a plan may be given in (``--units``), metres per unit.
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}

#: Plausible ranges, metres: building size, wall thickness, door width.
RANGES = {"extent": (2.0, 1000.0), "wall": (0.05, 0.6), "door": (0.7, 1.2)}

#: Fewest wall pairs / door swings needed to judge by them.
MIN_WALL_PAIRS = 4
MIN_DOORS = 1


class UnitReport(StrictModel):
    """The verdict of :func:`check_units` (lengths in metres, declared unit).

    Attributes
    ----------
    plausible : bool
        Every measurable criterion is in range under the declared unit.
    declared_unit : str
    likely_unit : str or None
        The declared unit when plausible, else the candidate that makes the
        building plausible (``None``: no candidate does).
    messages : list of str
        One line per criterion, then the advice.
    extents : list
        ``[[x_min, y_min], [x_max, y_max]]``, metres.
    size : tuple of float
        Bounding box width and height, metres.
    wall_thickness : float or None
    wall_pairs : int
        Parallel pairs the wall thickness was measured on.
    door_width : float or None
    doors : int
        Door swings found.
    scores : dict
        Criteria passed per candidate unit.
    """

    plausible: bool
    declared_unit: str
    likely_unit: str | None
    messages: list[str]
    extents: list
    size: tuple[float, float]
    wall_thickness: float | None
    wall_pairs: int
    door_width: float | None
    doors: int
    scores: dict[str, int]


def parallel_gaps(segments, max_angle: float = math.radians(2.0), min_overlap: float = 0.5,
                  chunk: int = 256) -> np.ndarray:
    """Distance from each segment to its nearest parallel, overlapping neighbour.

    Parameters
    ----------
    segments : array_like, shape (N, 2, 2)
    max_angle : float
        Largest direction difference of "parallel" segments, radians.
    min_overlap : float
        Least overlap of their projections, as a share of the shorter one.
    chunk : int
        Rows processed at once (memory ``chunk * N``).

    Returns
    -------
    ndarray, shape (N,)
        Perpendicular distance (midpoint of the neighbour to the line of the
        segment), NaN when there is none closer than the shorter length;
        collinear neighbours (distance 0) are ignored.
    """
    seg = np.asarray(segments, float).reshape(-1, 2, 2)
    length = segment_lengths(seg[:, 0], seg[:, 1])
    safe = np.where(length > 0, length, 1.0)
    u = (seg[:, 1] - seg[:, 0]) / safe[:, None]
    normal = np.column_stack([-u[:, 1], u[:, 0]])
    mid = seg.mean(axis=1)
    out = np.full(len(seg), np.nan)
    for lo in range(0, len(seg), chunk):
        rows = slice(lo, min(lo + chunk, len(seg)))
        parallel = np.abs(u[rows] @ u.T) >= math.cos(max_angle)
        dist = np.abs(normal[rows] @ mid.T - np.sum(normal[rows] * mid[rows], 1)[:, None])
        origin = np.sum(u[rows] * seg[rows, 0], 1)[:, None]
        t0, t1 = u[rows] @ seg[:, 0].T - origin, u[rows] @ seg[:, 1].T - origin
        overlap = (np.minimum(np.maximum(t0, t1), length[rows, None])
                   - np.maximum(np.minimum(t0, t1), 0.0))
        shorter = np.minimum(length[rows, None], length[None])
        good = (parallel & (overlap >= min_overlap * shorter) & (dist > 1e-9 * shorter)
                & (dist < shorter) & (shorter > 0))
        best = np.where(good, dist, np.inf).min(axis=1)
        out[rows] = np.where(np.isfinite(best), best, np.nan)
    return out


def wall_thickness(segments, max_segments: int = 400) -> tuple[float | None, int]:
    """Length-weighted median wall thickness and the number of pairs used.

    Only the ``max_segments`` longest segments are paired (walls are long);
    a pair counts when its distance is below a tenth of the segment length.
    ``(None, n)`` when fewer than :data:`MIN_WALL_PAIRS` pairs are found.
    """
    seg = np.asarray(segments, float).reshape(-1, 2, 2)
    length = segment_lengths(seg[:, 0], seg[:, 1])
    longest = np.argsort(-length, kind="stable")[:max_segments]
    gaps = parallel_gaps(seg[longest])
    weight = length[longest]
    thin = np.isfinite(gaps) & (gaps < 0.1 * weight)
    if thin.sum() < MIN_WALL_PAIRS:
        return None, int(thin.sum())
    order = np.argsort(gaps[thin])
    cum = np.cumsum(weight[thin][order])
    return float(gaps[thin][order][np.searchsorted(cum, cum[-1] / 2)]), int(thin.sum())


def arc_runs(segments, rel: float = 1e-6, max_step: float = math.pi / 8 + 1e-9):
    """Circular arcs recovered from runs of consecutive equal chords, with their chords.

    A run is two or more consecutive segments, each starting where the
    previous ends, of equal length, turning by the same angle (at most
    ``max_step``) -- the way plan readers flatten arcs.

    Returns
    -------
    first, chords : ndarray of int, shape (A,)
        Index of each arc's first chord and its number of chords.
    center : ndarray, shape (A, 2)
    radius, sweep : ndarray, shape (A,)
        Metres and radians.
    ends : ndarray, shape (A, 2, 2)
        First and last vertex of each arc.
    """
    seg = np.asarray(segments, float).reshape(-1, 2, 2)
    if len(seg) < 2:
        none = np.zeros(0, int)
        return none, none, np.zeros((0, 2)), np.zeros(0), np.zeros(0), np.zeros((0, 2, 2))
    length = segment_lengths(seg[:, 0], seg[:, 1])
    heading = np.arctan2(*(seg[:, 1] - seg[:, 0]).T[::-1])
    scale = np.maximum(length[1:], length[:-1])
    turn = angle_diff(heading[1:], heading[:-1])
    link = (np.all(np.abs(seg[1:, 0] - seg[:-1, 1]) <= rel * scale[:, None], axis=1)
            & (np.abs(length[1:] - length[:-1]) <= rel * scale)
            & (np.abs(turn) > 1e-9) & (np.abs(turn) <= max_step))
    cont = np.zeros(len(link), bool)
    cont[1:] = link[1:] & link[:-1] & (np.abs(turn[1:] - turn[:-1]) <= 1e-6 * np.abs(turn[1:]))
    first = np.flatnonzero(link & ~cont)
    run = np.where(link, np.cumsum(link & ~cont) - 1, -1)
    links = np.bincount(run[run >= 0], minlength=len(first))
    step = np.abs(turn[first])
    radius = length[first] / (2 * np.sin(step / 2))
    u = (seg[first, 1] - seg[first, 0]) / length[first, None]
    inward = np.column_stack([-u[:, 1], u[:, 0]]) * np.sign(turn[first])[:, None]
    rise = np.sqrt(np.maximum(radius ** 2 - (length[first] / 2) ** 2, 0.0))
    center = seg[first].mean(axis=1) + inward * rise[:, None]
    ends = np.stack([seg[first, 0], seg[first + links, 1]], axis=1)
    return first, links + 1, center, radius, (links + 1) * step, ends


def flattened_arcs(segments, rel: float = 1e-6, max_step: float = math.pi / 8 + 1e-9):
    """Circular arcs recovered from runs of consecutive equal chords (:func:`arc_runs`).

    Returns
    -------
    center : ndarray, shape (A, 2)
    radius, sweep : ndarray, shape (A,)
        Metres and radians.
    ends : ndarray, shape (A, 2, 2)
        First and last vertex of each arc.
    """
    return arc_runs(segments, rel, max_step)[2:]


def _hinged(seg: np.ndarray, by_x: list, center, ends, reach) -> np.ndarray:
    """Per arc, whether a segment joins ``center`` to one of ``ends`` (within ``reach``).

    ``center`` (A, 2), ``ends`` (A, 2, 2), ``reach`` (A,); ``by_x`` holds per
    segment end ``k`` its sorted x and the order; a segment end within
    ``reach`` of the centre in x is a candidate hinge.
    """
    hinged = np.zeros(len(center), bool)
    for k in (0, 1):
        xs, order = by_x[k]
        lo = np.searchsorted(xs, center[:, 0] - reach)
        hi = np.searchsorted(xs, center[:, 0] + reach)
        count = hi - lo
        arc = np.repeat(np.arange(len(center)), count)
        cand = seg[order[np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count - lo,
                                                                    count)]]
        at_hinge = np.hypot(*(cand[:, k] - center[arc]).T) <= reach[arc]
        other, arc = cand[at_hinge, 1 - k], arc[at_hinge]
        near = np.minimum(np.hypot(*(other - ends[arc, 0]).T),
                          np.hypot(*(other - ends[arc, 1]).T)) <= reach[arc]
        hinged[arc[near]] = True
    return hinged


def door_swing_radii(segments, tol: float = 0.1) -> np.ndarray:
    """Radii of door swings: arcs of 10-120 degrees with a leaf from the centre.

    The leaf is a segment joining (within ``tol`` times the radius) the arc's
    centre and one of its ends.
    """
    seg = np.asarray(segments, float).reshape(-1, 2, 2)
    center, radius, sweep, ends = flattened_arcs(seg)
    swing = (sweep >= math.radians(10)) & (sweep <= math.radians(120))
    by_x = []
    for k in (0, 1):
        order = np.argsort(seg[:, k, 0], kind="stable")
        by_x.append((seg[order, k, 0], order))
    radius = radius[swing]
    found = _hinged(seg, by_x, center[swing], ends[swing], tol * radius)
    return np.array(radius[found], float)


def _in_range(value, key: str) -> bool:
    lo, hi = RANGES[key]
    return lo <= value <= hi


def _off_centre(value, key: str) -> float:
    lo, hi = RANGES[key]
    ratio = value / math.sqrt(lo * hi)
    return abs(math.log(ratio)) if math.isfinite(ratio) and ratio > 0 else math.inf


def _score(measures: dict, factor: float) -> tuple[int, float]:
    passed = sum(_in_range(v * factor, k) for k, v in measures.items())
    return passed, sum(_off_centre(v * factor, k) for k, v in measures.items())


def _describe(measures: dict, key: str, label: str) -> str:
    lo, hi = RANGES[key]
    if key not in measures:
        return f"{label}: not measurable"
    verdict = "plausible" if _in_range(measures[key], key) else "implausible"
    return f"{label} {measures[key]:.3g} m: {verdict} (expected {lo:g}-{hi:g} m)"


def _door_widths(plan, seg: np.ndarray) -> np.ndarray:
    """Radii of the swings left in ``seg`` and widths of the doors the reader found, metres."""
    found = np.asarray(getattr(plan, "doors", np.zeros((0, 2, 2))), float).reshape(-1, 2, 2)
    found = found[np.isfinite(found).all(axis=(1, 2))]
    return np.concatenate([door_swing_radii(seg), segment_lengths(found[:, 0], found[:, 1])])


def _judged_segments(plan):
    """The finite segments of ``plan``, and those of them that are opaque (panes and
    glazing are not walls).  A segment with a NaN or infinite end is left out: the
    conversion refuses it later (:func:`lfcs.mapping.convert.check_finite`), and the
    report's floats stay finite."""
    seg = np.asarray(plan.segments, float).reshape(-1, 2, 2)
    finite = np.isfinite(seg).all(axis=(1, 2))
    glass = getattr(plan, "transparent", None)
    if glass is not None and len(glass) == len(seg):
        return seg[finite], seg[finite & ~np.asarray(glass, bool)]
    return seg[finite], seg[finite]


def check_units(plan) -> UnitReport:
    """Judge whether ``plan`` (metres under its declared unit) is a plausible building.

    Parameters
    ----------
    plan : lfcs.mapping.plan.Plan
        Uses ``segments`` (metres), ``units``, ``units_source`` and ``scale``
        (metres per drawing unit); the wall thickness is measured on the
        opaque segments (``transparent`` false); door widths on the swings
        left in ``segments`` and the doors the reader found (``doors``).

    Returns
    -------
    UnitReport
        Criteria that cannot be measured (no parallel wall lines, no door
        swings) are left out of the verdict.
    """
    seg, opaque = _judged_segments(plan)
    pts = seg.reshape(-1, 2)
    lo, hi = (pts.min(0), pts.max(0)) if len(pts) else (np.zeros(2), np.zeros(2))
    size = hi - lo
    measures = {"extent": float(size.max())} if 0 < size.max() < math.inf else {}
    wall, pairs = wall_thickness(opaque)
    if wall is not None:
        measures["wall"] = wall
    doors = _door_widths(plan, seg)
    if len(doors) >= MIN_DOORS:
        measures["door"] = float(np.median(doors))
    scale = float(plan.scale) or 1.0
    scores = {unit: _score(measures, metres / scale) for unit, metres in UNITS.items()}
    plausible = bool(measures) and _score(measures, 1.0)[0] == len(measures)
    best = min(scores, key=lambda unit: (-scores[unit][0], scores[unit][1]))
    if plausible:
        likely = plan.units
    else:
        # the unit that makes the most measures plausible (one outlier measure, e.g. walls
        # drawn thin, does not hide it), if it does better than the declared one
        likely = best if measures and scores[best][0] > _score(measures, 1.0)[0] else None
    messages = [f"extents {size[0]:.3g} x {size[1]:.3g} m: "
                + ("plausible" if "extent" in measures and _in_range(measures["extent"], "extent")
                   else "implausible") + " (expected %g-%g m)" % RANGES["extent"],
                _describe(measures, "wall", f"wall thickness ({pairs} parallel pairs)"),
                _describe(measures, "door", f"door width ({len(doors)} door swings)")]
    declared = f"declared unit {plan.units!r} ({plan.units_source})"
    if plausible:
        messages.append(f"{declared} gives a plausible building")
    elif likely is not None:
        messages.append(f"{declared} gives an implausible building; the drawing is likely in "
                        f"{likely!r} ({scores[likely][0]} of {len(measures)} measures plausible; "
                        f"use --units {likely})")
    else:
        messages.append(f"{declared} gives an implausible building and no unit of "
                        f"{', '.join(UNITS)} makes it plausible")
    return UnitReport(plausible=plausible, declared_unit=plan.units, likely_unit=likely,
                      messages=messages, extents=[lo.tolist(), hi.tolist()],
                      size=(float(size[0]), float(size[1])), wall_thickness=wall,
                      wall_pairs=pairs, door_width=measures.get("door"), doors=len(doors),
                      scores={unit: sc[0] for unit, sc in scores.items()})
