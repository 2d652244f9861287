"""Sign-off of a building: localization error and lost time per laser height and crowd.

One task per (crowd, run): a seeded crowded walk (:func:`~lfcs.simulation.scenario.
build_scenario`) with one laser per height on the same robot -- same route, odometry
and people for every height --, each laser's log localized against the map cut at
its height, the estimates compared with the truth at every scan.  Run ``i`` uses
seed ``seed + i`` for every crowd, so the crowds differ only in their people; each
laser's noise is keyed by its height, so a height's scores do not depend on the
other heights asked for.
Every task is a pure function of its arguments: the results do not depend on the
executor (:mod:`lfcs.parallel`).  The EKF is the ``localize`` callable passed in
(``localize(linemap, events)`` -> estimates, e.g. :func:`lfcs.localize`).

Metres, radians (degrees in the table), seconds.
"""

from __future__ import annotations

import math

import numpy as np

from lfcs.linemap import LineMap
from lfcs.localization.evaluation import pose_errors
from lfcs.simulation.robot import LaserSpec
from lfcs.simulation.scenario import build_scenario

__all__ = ["LOST_THRESHOLD", "signoff_task", "signoff_rows", "best_height"]

#: A scan whose position error exceeds this is counted as "off" (metres).
LOST_THRESHOLD = 0.5


def _streams(scenario, heights):
    """Per laser: its events (the shared odometry and its scans); the truth by time."""
    events = [[] for _ in heights]
    truth = {}
    for k, event, row in scenario.streams([LaserSpec(height=h) for h in heights], keyed=True):
        for j, stream in enumerate(events):
            if k is None or k == j:
                stream.append(event)
        if k == 0:
            truth[row[0]] = row[1:]
    return events, truth


def signoff_task(task, *, linemap: LineMap, heights, seconds: float, seed: int, localize,
                 clutter: float = 0.0, threshold: float = LOST_THRESHOLD, source=None) -> dict:
    """One crowded walk seen by a laser at each height: per-height scores.

    Parameters
    ----------
    task : tuple (int, int)
        ``(people, run)``: people walking at once, run index (seed ``seed + run``).
    linemap : LineMap
        The whole map (faces with their height intervals).
    heights : sequence of float
        Laser heights, metres.
    seconds : float
        Duration of the walk.
    seed : int
    localize : callable
    clutter : float
        Unmapped boxes per 100 m² of free space.
    threshold : float
        Position error (m) above which a scan counts as off.
    source : str, optional
        The map's file name, for error messages.

    Returns
    -------
    dict
        ``people``, ``run``, ``free_area_m2`` and ``heights``: per height the scans,
        the per-scan position and heading errors' sum and max, lost and off scans.
    """
    people, run = task
    scenario = build_scenario(linemap, seed=seed + run, seconds=seconds, people=people,
                              clutter=clutter, source=source)
    events, truth = _streams(scenario, heights)
    out = []
    for h, stream in zip(heights, events):
        est = list(localize(linemap.at_height(h), stream))
        err = pose_errors(est, truth)
        pos = np.hypot(err[:, 0], err[:, 1])
        out.append({"height": float(h), "scans": int(pos.size), "pos_sum": float(pos.sum()),
                    "pos_max": float(pos.max(initial=0.0)),
                    "heading_sum": float(err[:, 2].sum()),
                    "heading_max": float(err[:, 2].max(initial=0.0)),
                    "lost": int(sum(bool(e.lost) for e in est)),
                    "off": int(np.count_nonzero(~(pos <= threshold))),
                    "matched": float(sum(e.n_matched for e in est))})
    return {"people": int(people), "run": int(run), "free_area_m2": scenario.world.free_area,
            "heights": out}


def _r(value: float, digits: int = 5) -> float:
    return round(float(value), digits)


def signoff_rows(results, heights, people, *, rate: float = LaserSpec().rate) -> list[dict]:
    """The table: one row per (height, people) over the runs of :func:`signoff_task`.

    Position and heading errors are means over every scan of every run and the
    largest; lost (the filter's own flag) and off (error above the threshold) are
    in seconds of the runs' total and as fractions of their scans.
    """
    rows = []
    for h in heights:
        for p in people:
            cells = [c for r in results if r["people"] == p for c in r["heights"]
                     if c["height"] == float(h)]
            area = np.mean([r["free_area_m2"] for r in results if r["people"] == p])
            scans = sum(c["scans"] for c in cells)
            lost, off = sum(c["lost"] for c in cells), sum(c["off"] for c in cells)
            rows.append({
                "height_m": float(h), "people": int(p),
                "people_per_100m2": _r(100.0 * p / area, 3), "runs": len(cells),
                "scans": scans,
                "mean_position_m": _r(sum(c["pos_sum"] for c in cells) / scans),
                "max_position_m": _r(max(c["pos_max"] for c in cells)),
                "mean_heading_deg": _r(math.degrees(sum(c["heading_sum"] for c in cells) / scans)),
                "max_heading_deg": _r(math.degrees(max(c["heading_max"] for c in cells))),
                "matched_per_scan": _r(sum(c["matched"] for c in cells) / scans, 3),
                "lost_s": _r(lost / rate, 3), "lost_fraction": _r(lost / scans),
                "off_s": _r(off / rate, 3), "off_fraction": _r(off / scans)})
    return rows


def best_height(rows) -> float | None:
    """The height with the least off time, then the least mean position error, in the
    densest crowd of ``rows`` (:func:`signoff_rows`); ``None`` without rows."""
    if not rows:
        return None
    densest = max(r["people"] for r in rows)
    pick = min((r for r in rows if r["people"] == densest),
               key=lambda r: (r["off_fraction"], r["mean_position_m"], r["height_m"]))
    return pick["height_m"]
