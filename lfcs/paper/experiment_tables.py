"""The paper's printed §6 values and the aggregation of :mod:`lfcs.paper.experiments` runs.

:data:`PAPER_TABLE4` (positioning error during motion, metres and -- as
printed, without unit -- theta), :data:`PAPER_TABLE1` (Upsilon, mean and std),
:data:`PAPER_FEATURES` (features per scan in simulation).  :func:`table4`, :func:`table1_band`,
:func:`features_band`, :func:`corridor_fixtures`,
:func:`table1`, :func:`fig8` and :func:`features_per_scan` turn task results
into the report's sections.
"""

from __future__ import annotations

import numpy as np

from lfcs.paper.convergence import convergence, spread
from lfcs.paper.experiments import FEATURE_VIEWS, VIEW_HEIGHTS

__all__ = ["SIZES", "PAPER_TABLE4", "PAPER_TABLE1", "PAPER_FEATURES", "table4", "table1", "fig8",
           "features_per_scan", "table1_band", "features_band", "corridor_fixtures"]

SIZES = (10, 20, 40, 80)
PAPER_TABLE4 = {
    "not_lfcs": {"x": [0.070, 0.115, 0.164, 0.094], "y": [0.074, 0.117, 0.067, 0.080],
                 "theta": [0.036, 0.047, 0.036, 0.090]},
    "lfcs": {"x": [0.060, 0.052, 0.061, 0.078], "y": [0.062, 0.058, 0.080, 0.056],
             "theta": [0.015, 0.012, 0.009, 0.080]},
}
PAPER_TABLE1 = {
    "rooms": {"top_bottom": {"mean": 0.31, "std": 0.17}, "top_mid": {"mean": 0.65, "std": 0.2},
              "mid_bottom": {"mean": 0.50, "std": 0.22}},
    "corridors": {"top_bottom": {"mean": 1.03, "std": 0.3}, "top_mid": {"mean": 1.05, "std": 0.24},
                  "mid_bottom": {"mean": 0.99, "std": 0.22}},
}
PAPER_FEATURES = {"lfcs": [2, 3], "not_lfcs": [18, 19]}


def _r(v) -> float:
    return round(float(v), 5)


def table4(results, sizes=SIZES) -> dict:
    """Mean over seeds of each run's mean |error| per size, LFCS vs not; ``std``: the
    spread of the runs' means across seeds (population std, 0 with one seed), ``seeds``:
    the runs per size."""
    out = {"sizes_m": list(sizes), "paper": PAPER_TABLE4}
    for key, flag in (("lfcs", True), ("not_lfcs", False)):
        runs = [[r for r in results if r["size"] == s and r["lfcs"] == flag] for s in sizes]
        out[key] = {c: [_r(np.mean([r[c] for r in rs])) for rs in runs]
                    for c in ("x", "y", "theta")}
        out[key]["std"] = {c: [_r(np.std([r[c] for r in rs])) for rs in runs]
                           for c in ("x", "y", "theta")}
        out[key]["seeds"] = [len(rs) for rs in runs]
        out[key]["lost_scans"] = [int(sum(r["lost"] for r in rs)) for rs in runs]
    return out


def table1(results) -> dict:
    """Mean and std of every Upsilon over all scans of rooms and of corridors."""
    out = {"paper": PAPER_TABLE1, "ratio": "U_i / U_j (exact, Eq. 3 without C_i = C_j)"}
    for key, kind in (("rooms", "room"), ("corridors", "corridor")):
        out[key] = {}
        for name in ("top_bottom", "top_mid", "mid_bottom"):
            vals = np.concatenate([r[name] for r in results if r["kind"] == kind])
            vals = vals[np.isfinite(vals)]
            out[key][name] = {"mean": _r(vals.mean()), "std": _r(vals.std()), "scans": int(vals.size)}
    return out


def fig8(results, rate: float = 4.0, threshold_m: float = 0.01) -> dict:
    """Position error over time, LFCS vs not: mean and std over seeds of |error| x, y,
    theta, and every run (``runs``: its seed, its xy error series and its
    :func:`~lfcs.paper.convergence.convergence` at ``threshold_m``), with the mean and
    spread of the times to reach and to stay under it and of the largest error after
    (``None`` = never; those runs are counted in ``never``, not averaged as 0 s)."""
    out = {"rate_hz": rate, "threshold_m": threshold_m}
    for key, flag in (("lfcs", True), ("not_lfcs", False)):
        mine = [r for r in results if r["lfcs"] == flag]
        err = np.array([r["errors"] for r in mine])   # (seeds, T, 3)
        xy = np.hypot(err[..., 0], err[..., 1])
        runs = [{"seed": r["seed"], **convergence(e, rate, threshold_m),
                 "start_m": _r(e[0]), "xy_m": np.round(e, 5).tolist()}
                for r, e in zip(mine, xy)]
        out[key] = {"mean": np.round(err.mean(0), 5).tolist(),
                    "std": np.round(err.std(0), 5).tolist(), "seeds": int(err.shape[0]),
                    "lost_scans": int(sum(r["lost"] for r in mine)), "runs": runs,
                    "final_mean_xy": [_r(v) for v in err[:, -1, :2].mean(0)]}
        for name in ("reach_s", "stay_s", "max_after_reach_m"):
            out[key][name] = spread([run[name] for run in runs])
        out[key]["climbs_back"] = sum(run["climbs_back"] for run in runs)
    return out


def _t_interval(per_seed, level: float = 0.95) -> dict:
    """Mean of ``per_seed`` values and its two-sided Student-t interval over seeds
    (``low``/``high`` ``None`` with fewer than two seeds)."""
    from scipy.stats import t as student_t

    v = np.asarray([x for x in per_seed if np.isfinite(x)], dtype=float)
    out = {"mean": _r(v.mean()) if v.size else None, "seeds": int(v.size), "low": None,
           "high": None}
    if v.size >= 2:
        half = student_t.ppf(0.5 + level / 2, v.size - 1) * v.std(ddof=1) / np.sqrt(v.size)
        out["low"], out["high"] = _r(v.mean() - half), _r(v.mean() + half)
    return out


def table1_band(results, people, clutter, level: float = 0.95) -> dict:
    """Table 1's rooms over a crowd x clutter grid: per cell, Upsilon top/bottom, top/mid
    and mid/bottom as the mean over seeds of each seed's mean over its scans, with a
    Student-t ``level`` interval over seeds (each seed: its own room, crowd and pose).
    ``results``: :func:`~lfcs.paper.experiments.table1_task` rooms carrying
    ``people_per_100m2`` and ``clutter_per_100m2``."""
    cells = []
    for p in people:
        for c in clutter:
            mine = [r for r in results if r["kind"] == "room" and r["people_per_100m2"] == p
                    and r["clutter_per_100m2"] == c]
            cell = {"people_per_100m2": p, "clutter_per_100m2": c}
            for name in ("top_bottom", "top_mid", "mid_bottom"):
                cell[name] = _t_interval([np.nanmean(r[name]) for r in mine], level)
            cells.append(cell)
    return {"people_per_100m2": list(people), "clutter_per_100m2": list(clutter),
            "interval": f"Student-t {level:.0%} over seeds of the per-seed mean",
            "paper": PAPER_TABLE1["rooms"], "paper_density": "not stated", "cells": cells}


def features_per_scan(results) -> dict:
    """Mean extracted and matched lines per scan of the Table 4 runs, LFCS vs not."""
    out = {"paper": PAPER_FEATURES}
    for key, flag in (("lfcs", True), ("not_lfcs", False)):
        runs = [r for r in results if r["lfcs"] == flag]
        out[key] = _r(np.mean([r["matched"] for r in runs]))
        out[key + "_interval"] = _t_interval([r["matched"] for r in runs])
        out[key + "_extracted"] = _r(np.mean([r["extracted"] for r in runs]))
    return out


def _cells_where(results, **match):
    return [r for r in results if all(r[k] == v for k, v in match.items())]


def _feature_intervals(runs, level) -> dict:
    """Per view of ``runs``' ``features``: lines extracted and matched per scan, the mean
    over seeds of each seed's mean with its t-interval (``{}`` when none has features)."""
    runs = [r for r in runs if "features" in r]
    if not runs:
        return {}
    return {view: {n: _t_interval([r["features"][view][n] for r in runs], level)
                   for n in ("extracted", "matched")} for view in runs[0]["features"]}


def features_band(results, people, clutter, level: float = 0.95) -> dict:
    """Lines per scan at the top (LFCS, 2.0 m) and bottom (0.1 m) views of the Table 1
    band's rooms (:func:`table1_band`'s runs: the same scans, a still robot localized
    from its true pose), per crowd x clutter cell, with a Student-t ``level`` interval
    over seeds, beside the paper's 2-3 (LFCS) and 18-19 (elsewhere, no crowd stated)."""
    cells = []
    for p in people:
        for c in clutter:
            mine = _cells_where(results, kind="room", people_per_100m2=p, clutter_per_100m2=c)
            cells.append({"people_per_100m2": p, "clutter_per_100m2": c,
                          **_feature_intervals(mine, level)})
    return {"people_per_100m2": list(people), "clutter_per_100m2": list(clutter),
            "heights_m": {v: VIEW_HEIGHTS[i] for v, i in FEATURE_VIEWS.items()},
            "interval": f"Student-t {level:.0%} over seeds of the per-seed mean",
            "paper": {"top": PAPER_FEATURES["lfcs"], "bottom": PAPER_FEATURES["not_lfcs"]},
            "cells": cells}


def _paired(with_, without, name, level) -> dict:
    """t-interval over seeds of the per-seed difference of mean ``name`` (with - without)."""
    base = {r["seed"]: np.nanmean(r[name]) for r in without}
    return _t_interval([np.nanmean(r[name]) - base[r["seed"]] for r in with_
                        if r["seed"] in base], level)


def corridor_fixtures(results, people, fixture_sets, level: float = 0.95) -> dict:
    """Table 1's corridors with and without fixtures: per crowd density and fixture set
    (``fixture_sets``: name -> :func:`~lfcs.simulation.paper_rooms.paper_corridor`
    keyword arguments, ``"none"`` the bare corridor), Upsilon with its t-interval over
    seeds, the paired difference to the bare corridor of the same seeds (``vs_none``)
    and the lines per scan at the top and bottom views."""
    cells = []
    for p in people:
        bare = _cells_where(results, kind="corridor", people_per_100m2=p, fixtures={})
        for name, fx in fixture_sets.items():
            mine = _cells_where(results, kind="corridor", people_per_100m2=p, fixtures=fx)
            cell = {"people_per_100m2": p, "fixtures": name, "per_10m": fx}
            for n in ("top_bottom", "top_mid", "mid_bottom"):
                cell[n] = _t_interval([np.nanmean(r[n]) for r in mine], level)
            cell["vs_none"] = {n: _paired(mine, bare, n, level) for n in ("top_bottom", "top_mid")}
            cells.append({**cell, "features": _feature_intervals(mine, level)})
    return {"people_per_100m2": list(people), "fixture_sets": dict(fixture_sets),
            "corridor_m": [30.0, 2.5], "paper": PAPER_TABLE1["corridors"],
            "interval": f"Student-t {level:.0%} over seeds of the per-seed mean",
            "cells": cells}
