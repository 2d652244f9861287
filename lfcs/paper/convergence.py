"""Convergence of one run's position error (the paper's Fig. 8, run by run).

:func:`convergence` reads a per-scan error series: the time it first gets under a
threshold, the time from which it stays under it, and the largest error after it
first got there.  A run that never gets (or never stays) under the threshold
reads ``None`` ("never"), not 0 s.  :func:`spread` is the mean and population
standard deviation of the runs that did converge, with how many did.

Metres, seconds.
"""

from __future__ import annotations

import numpy as np

__all__ = ["convergence", "spread"]


def convergence(error_m, rate_hz: float, threshold_m: float = 0.01) -> dict:
    """Times to reach and to stay under ``threshold_m`` of one error series.

    Parameters
    ----------
    error_m : array_like, shape (T,)
        Position error of each scan, metres (scan ``k`` at ``k / rate_hz`` s).
    rate_hz : float
        Scan rate, Hz.
    threshold_m : float
        The threshold, metres.

    Returns
    -------
    dict
        ``reach_s`` (first scan under the threshold, seconds, or ``None``),
        ``stay_s`` (the first scan from which every later one is under it, or
        ``None``), ``max_after_reach_m`` (the largest error from ``reach_s`` on,
        or ``None``), ``climbs_back`` (under, then above again).
    """
    err = np.asarray(error_m, dtype=float)
    under = err < threshold_m
    if not under.any():
        return {"reach_s": None, "stay_s": None, "max_after_reach_m": None,
                "climbs_back": False}
    first = int(np.argmax(under))
    above = np.flatnonzero(~under)
    last_above = int(above[-1]) if above.size else -1
    stay = None if last_above == err.size - 1 else (last_above + 1) / rate_hz
    return {"reach_s": first / rate_hz, "stay_s": stay,
            "max_after_reach_m": float(err[first:].max()),
            "climbs_back": bool(last_above > first)}


def spread(values) -> dict:
    """Mean and population std of the non-``None`` ``values``; ``count`` of them, ``never``
    the number of ``None`` (both ``None`` in mean/std when every value is ``None``)."""
    got = np.array([v for v in values if v is not None], dtype=float)
    never = sum(v is None for v in values)
    if got.size == 0:
        return {"mean": None, "std": None, "count": 0, "never": never}
    return {"mean": round(float(got.mean()), 5), "std": round(float(got.std()), 5),
            "count": int(got.size), "never": never}
