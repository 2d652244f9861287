"""People as a laser sees them: the statistics a people simulator must match.

Pure functions of a scan sequence (``ranges`` of shape ``(T, N)``, metres, ``0`` or
non-finite = no return; ``bearings`` of shape ``(N,)``, radians) from a laser that
stands still, so that what is nearer than the static background is a person:

* :func:`background` -- each beam's static range: a high percentile of its returns
  over time (people pass, the wall stays), ``range_max`` for beams that return in
  fewer than half of the scans (the background is out of range);
* :func:`people_mask` -- the returns nearer than the background by ``margin_m``;
* :func:`people_statistics` -- leg (cluster) width and leg spacing as seen by the
  laser, range discontinuities per scan (and their excess over the background's
  own, which is the people's share and does not depend on the room), the fraction of returns hitting people,
  and the time variance of the unevenness U (:mod:`lfcs.scans.unevenness`) over
  windows of scans; each as its median and 10th-90th percentiles.

Metres, radians.
"""

from __future__ import annotations

import numpy as np

from lfcs.scans.unevenness import unevenness

__all__ = ["background", "people_mask", "clusters", "people_statistics", "compare", "STATISTICS"]

#: The statistics :func:`compare` checks.
STATISTICS = ("leg_width_m", "leg_spacing_m", "discontinuities_over_background",
              "people_beam_fraction", "u_time_variance")


def _valid(ranges, range_max: float) -> np.ndarray:
    r = np.asarray(ranges, dtype=float)
    return np.isfinite(r) & (r > 0) & (r < range_max)


def background(ranges, range_max: float, *, percentile: float = 90.0) -> np.ndarray:
    """Static range of each beam, shape ``(N,)``, metres (see the module docstring)."""
    r = np.asarray(ranges, dtype=float)
    valid = _valid(r, range_max)
    out = np.full(r.shape[1], float(range_max))
    seen = valid.mean(0) >= 0.5
    if seen.any():
        out[seen] = np.nanpercentile(np.where(valid, r, np.nan)[:, seen], percentile, axis=0)
    return out


def people_mask(ranges, range_max: float, *, margin_m: float = 0.2) -> np.ndarray:
    """Returns nearer than :func:`background` by more than ``margin_m``, shape ``(T, N)``."""
    r = np.asarray(ranges, dtype=float)
    return _valid(r, range_max) & (r < background(r, range_max) - margin_m)


def clusters(mask_row, points_row):
    """Runs of consecutive ``True`` beams of one scan: ``(widths_m, centroids (K, 2))``;
    a width is the distance between a run's end points (0 for a single beam)."""
    m = np.r_[False, np.asarray(mask_row, bool), False].astype(np.int8)
    starts, ends = np.flatnonzero(np.diff(m) == 1), np.flatnonzero(np.diff(m) == -1)
    pts = np.asarray(points_row, dtype=float)
    widths = np.array([np.hypot(*(pts[e - 1] - pts[s])) for s, e in zip(starts, ends)])
    cents = np.array([pts[s:e].mean(0) for s, e in zip(starts, ends)]).reshape(-1, 2)
    return widths, cents


def _band(values) -> dict:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"median": None, "p10": None, "p90": None, "n": 0}
    p10, med, p90 = np.percentile(v, [10, 50, 90])
    return {"median": round(float(med), 5), "p10": round(float(p10), 5),
            "p90": round(float(p90), 5), "n": int(v.size)}


def _discontinuities(ranges, valid, jump_m: float) -> np.ndarray:
    """Neighbouring returns more than ``jump_m`` apart, per scan, shape ``(T,)``."""
    both = valid[:, 1:] & valid[:, :-1]
    jumps = np.abs(np.diff(np.where(valid, ranges, 0.0), axis=1)) > jump_m
    return (both & jumps).sum(1)


def people_statistics(ranges, bearings, range_max: float, *, margin_m: float = 0.2,
                      jump_m: float = 0.3, pair_m: float = 0.8, window: int = 40,
                      min_leg_beams: int = 2) -> dict:
    """The people statistics of a still laser's scans (see the module docstring).

    Parameters
    ----------
    ranges : array_like, shape (T, N)
        Metres; ``0``, non-finite or ``>= range_max``: no return.
    bearings : array_like, shape (N,)
        Radians.
    range_max : float
        Metres.
    margin_m : float
        How much nearer than the background a person is (metres).
    jump_m : float
        A range discontinuity: neighbouring returns this far apart (metres).
    pair_m : float
        Neighbouring clusters with centroids nearer than this are a leg pair (metres).
    window : int
        Scans per window of the time variance of U.
    min_leg_beams : int
        Fewer people beams than this in a run: noise, not a leg.
    """
    r = np.asarray(ranges, dtype=float)
    b = np.asarray(bearings, dtype=float)
    valid = _valid(r, range_max)
    mask = people_mask(r, range_max, margin_m=margin_m)
    pts = np.stack([np.where(valid, r, 0) * np.cos(b), np.where(valid, r, 0) * np.sin(b)], -1)
    widths, spacing = [], []
    for k in range(r.shape[0]):
        w, c = clusters(mask[k], pts[k])
        counts = np.diff(np.flatnonzero(np.diff(np.r_[0, mask[k].astype(np.int8), 0]) != 0))[::2]
        keep = counts >= min_leg_beams
        w, c = w[keep], c[keep]
        widths.extend(w)
        gaps = np.hypot(*np.diff(c, axis=0).T) if len(c) > 1 else np.empty(0)
        spacing.extend(gaps[gaps < pair_m])
    bg = background(r, range_max)[None]
    extra = _discontinuities(r, valid, jump_m) - _discontinuities(bg, _valid(bg, range_max), jump_m)
    u = unevenness(pts, valid)
    u_var = [np.nanvar(u[s:s + window]) for s in range(0, len(u) - window + 1, window)]
    return {"leg_width_m": _band(widths), "leg_spacing_m": _band(spacing),
            "discontinuities_per_scan": _band(_discontinuities(r, valid, jump_m)),
            "discontinuities_over_background": _band(extra),
            "people_beam_fraction": _band(mask.sum(1) / np.maximum(valid.sum(1), 1)),
            "u_time_variance": _band(u_var), "scans": int(r.shape[0]),
            "beams": int(r.shape[1])}


def compare(real: dict, simulated: dict) -> dict:
    """Per statistic: is the simulated median inside the real 10th-90th percentiles?

    The tolerance is the real scans' own spread over time (scan to scan, leg to leg):
    the simulated people are a population model, not these people, so their typical
    value must be one the real scene shows often, not the real median itself."""
    out = {}
    for name in STATISTICS:
        r, s = real[name], simulated[name]
        out[name] = bool(s["median"] is not None and r["p10"] is not None
                         and r["p10"] <= s["median"] <= r["p90"])
    return out
