"""The paper's printed §6 values and the aggregation of :mod:`lfcs.paper.experiments` runs.

:data:`PAPER_TABLE4` (positioning error during motion, metres and -- as
printed, without unit -- theta), :data:`PAPER_TABLE1` (Upsilon, mean and std),
:data:`PAPER_FEATURES` (features per scan in simulation).  :func:`table4`,
:func:`table1`, :func:`fig8` and :func:`features_per_scan` turn task results
into the report's sections.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SIZES", "PAPER_TABLE4", "PAPER_TABLE1", "PAPER_FEATURES", "table4", "table1", "fig8",
           "features_per_scan"]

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


def fig8(results, rate: float = 4.0) -> dict:
    """Position error over time (mean and std over seeds), x, y, theta, LFCS vs not."""
    out = {"rate_hz": rate}
    for key, flag in (("lfcs", True), ("not_lfcs", False)):
        err = np.array([r["errors"] for r in results if r["lfcs"] == flag])   # (seeds, T, 3)
        out[key] = {"mean": np.round(err.mean(0), 5).tolist(),
                    "std": np.round(err.std(0), 5).tolist(), "seeds": int(err.shape[0]),
                    "lost_scans": int(sum(r["lost"] for r in results if r["lfcs"] == flag))}
        final = err[:, -1, :2].mean(0)
        out[key]["final_mean_xy"] = [_r(v) for v in final]
        within = (np.hypot(err[..., 0], err[..., 1]) < 0.01).argmax(1) / rate
        out[key]["mean_time_to_1cm_s"] = _r(within.mean())
    return out


def features_per_scan(results) -> dict:
    """Mean extracted and matched lines per scan of the Table 4 runs, LFCS vs not."""
    out = {"paper": PAPER_FEATURES}
    for key, flag in (("lfcs", True), ("not_lfcs", False)):
        runs = [r for r in results if r["lfcs"] == flag]
        out[key] = _r(np.mean([r["matched"] for r in runs]))
        out[key + "_extracted"] = _r(np.mean([r["extracted"] for r in runs]))
    return out
