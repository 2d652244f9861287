"""The unevenness index U (paper §3, Eqs. 2-3), roughness indicators and their time statistics.

``U = P / C``: ``P`` is the length of the polyline through the scan points in
beam order, ``C`` the chord from the first to the last point.  ``U >= 1``,
``U = 1`` for collinear points.

Policies (documented in ``docs/unevenness.md``)
-----------------------------------------------
invalid beams
    Never used as points.  ``invalid="bridge"`` (default) joins the valid
    points on either side of an invalid run (the polyline of the valid
    points); ``invalid="break"`` leaves the jump across an invalid run out of
    ``P``.  The chord always joins the first and last *valid* points.
``C -> 0``
    When ``C <= min_chord`` (default 1 mm) or fewer than two valid points:
    ``degenerate="nan"`` (default) gives ``NaN``, ``"inf"`` gives ``inf``
    for U (``NaN`` for the indicators), ``"raise"`` raises
    :class:`~lfcs.errors.GeometryError`.

Indicators (on the deviation profile)
-------------------------------------
``z_k`` is the signed distance (metres) of valid point ``k`` from the chord
line, ``m`` the mean of ``z``:  ``Ra = mean |z - m|``, ``Rq = sqrt(mean (z -
m)^2)``, ``Rt = max z - min z`` (whole profile), ``Ry`` = the largest
peak-to-valley height within one of ``parts`` (default 5, ISO 4287 sampling
lengths) consecutive equal parts of the profile, ``HSC`` = the number of
maximal runs of consecutive points with ``z - m > hsc_level`` (default 0).

All functions are vectorized over leading axes: points ``(..., n, 2)`` with a
validity mask ``(..., n)``.
"""

from __future__ import annotations

import numpy as np

from lfcs.errors import GeometryError
from lfcs.scans.scan import LaserScan

__all__ = [
    "INDICATORS",
    "polyline_chord",
    "unevenness",
    "unevenness_ratio",
    "window_views",
    "profile_deviation",
    "roughness_indicators",
    "scan_indicators",
    "laser_scan_profile",
]

#: Names of the per-scan quantities of :func:`scan_indicators`, in order.
INDICATORS = ("U", "P", "C", "Ra", "Rq", "Rt", "Ry", "HSC")


def _previous_valid(valid):
    """Index of the previous valid beam of each beam (``-1`` when none), shape (..., n)."""
    n = valid.shape[-1]
    idx = np.where(valid, np.arange(n), -1)
    last = np.maximum.accumulate(idx, axis=-1)
    prev = np.full_like(last, -1)
    prev[..., 1:] = last[..., :-1]
    return prev


def _ends(valid):
    """First and last valid index (0 when none), shape (...)."""
    n = valid.shape[-1]
    first = np.argmax(valid, axis=-1)
    last = n - 1 - np.argmax(valid[..., ::-1], axis=-1)
    return first, last


def polyline_chord(points, valid=None, *, invalid: str = "bridge"):
    """Polyline length ``P`` and chord ``C`` of scan points.

    Parameters
    ----------
    points : array_like, shape (..., n, 2)
        Points in beam order, metres (values at invalid beams are ignored).
    valid : array_like of bool, shape (..., n), optional
        Default: all finite points.
    invalid : {"bridge", "break"}
        See the module docstring.

    Returns
    -------
    P, C : ndarray, shape (...)
        Metres; ``C = 0`` when fewer than two valid points.
    count : ndarray of int, shape (...)
        Valid points used.
    """
    if invalid not in ("bridge", "break"):
        raise ValueError(f"invalid must be 'bridge' or 'break', got {invalid!r}")
    p = np.asarray(points, float)
    valid = np.all(np.isfinite(p), axis=-1) if valid is None else np.asarray(valid, bool)
    valid = valid & np.all(np.isfinite(p), axis=-1)
    p = np.where(valid[..., None], p, 0.0)
    prev = _previous_valid(valid)
    n = valid.shape[-1]
    link = valid & (prev >= 0)
    if invalid == "break":
        link &= prev == np.arange(n) - 1
    prev_pts = np.take_along_axis(p, np.maximum(prev, 0)[..., None], axis=-2)
    steps = np.where(link, np.linalg.norm(p - prev_pts, axis=-1), 0.0)
    first, last = _ends(valid)
    ends = np.take_along_axis(p, np.stack([first, last], -1)[..., None], axis=-2)
    count = np.count_nonzero(valid, axis=-1)
    chord = np.where(count >= 2, np.linalg.norm(ends[..., 1, :] - ends[..., 0, :], axis=-1), 0.0)
    return steps.sum(axis=-1), chord, count


def _degenerate_mask(C, count, min_chord, degenerate):
    if degenerate not in ("nan", "inf", "raise"):
        raise ValueError(f"degenerate must be 'nan', 'inf' or 'raise', got {degenerate!r}")
    bad = (count < 2) | (C <= min_chord)
    if degenerate == "raise" and np.any(bad):
        raise GeometryError(f"chord of {np.count_nonzero(bad)} profile(s) is <= {min_chord} m "
                            "or has fewer than two valid points: U is unbounded")
    return bad


def unevenness(points, valid=None, *, invalid: str = "bridge", min_chord: float = 1e-3,
               degenerate: str = "nan"):
    """The unevenness index ``U = P / C`` (Eq. 2).

    Parameters
    ----------
    points, valid, invalid
        As in :func:`polyline_chord`.
    min_chord : float
        Chords at or below this (metres) are degenerate.
    degenerate : {"nan", "inf", "raise"}

    Returns
    -------
    ndarray, shape (...)
        Dimensionless, ``>= 1``.
    """
    P, C, count = polyline_chord(points, valid, invalid=invalid)
    return _ratio(P, C, count, min_chord, degenerate)


def _ratio(P, C, count, min_chord, degenerate):
    """``P / C`` with the degenerate policy of :func:`unevenness`."""
    bad = _degenerate_mask(C, count, min_chord, degenerate)
    fill = np.inf if degenerate == "inf" else np.nan
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(bad, fill, P / np.where(bad, 1.0, C))


def unevenness_ratio(P_i, C_i, P_j, C_j, *, equal_chords: bool = True):
    """The unevenness ratio ``Upsilon_{i,j} = U_i / U_j`` (Eq. 3).

    Parameters
    ----------
    P_i, C_i, P_j, C_j : array_like
        Polyline lengths and chords at heights ``i`` and ``j``, metres.
    equal_chords : bool
        ``True`` (the paper): assume ``C_i = C_j``, i.e. ``P_i / P_j``;
        ``False``: the exact ratio of the two U.

    Returns
    -------
    ndarray
    """
    P_i, P_j = np.asarray(P_i, float), np.asarray(P_j, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        if equal_chords:
            return P_i / P_j
        return (P_i / np.asarray(C_i, float)) / (P_j / np.asarray(C_j, float))


def window_views(points, valid, window: int):
    """Split the beams into disjoint windows of ``window`` consecutive beams.

    The last, shorter window is padded with invalid beams.

    Returns
    -------
    points : ndarray, shape (..., W, window, 2)
    valid : ndarray of bool, shape (..., W, window)
    """
    if window < 2:
        raise ValueError(f"window must be at least 2 beams, got {window}")
    p = np.asarray(points, float)
    v = np.asarray(valid, bool)
    n = v.shape[-1]
    pad = (-n) % window
    p = np.concatenate([p, np.zeros(p.shape[:-2] + (pad, 2))], axis=-2)
    v = np.concatenate([v, np.zeros(v.shape[:-1] + (pad,), bool)], axis=-1)
    W = (n + pad) // window
    return p.reshape(p.shape[:-2] + (W, window, 2)), v.reshape(v.shape[:-1] + (W, window))


def profile_deviation(points, valid):
    """Signed distance of each point from the chord line (first to last valid point).

    Returns
    -------
    ndarray, shape (..., n)
        Metres, positive to the left of the chord direction; ``NaN`` at
        invalid beams and where the chord is shorter than 1e-12 m.
    """
    p = np.asarray(points, float)
    valid = np.asarray(valid, bool)
    first, last = _ends(valid)
    ends = np.take_along_axis(np.where(valid[..., None], p, 0.0),
                              np.stack([first, last], -1)[..., None], axis=-2)
    direction = ends[..., 1, :] - ends[..., 0, :]
    length = np.linalg.norm(direction, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = direction / np.where(length > 1e-12, length, np.nan)[..., None]
    rel = p - ends[..., :1, :]
    z = unit[..., None, 0] * rel[..., 1] - unit[..., None, 1] * rel[..., 0]
    return np.where(valid, z, np.nan)


def _part_peak_to_valley(z, valid, parts):
    """Largest peak-to-valley height over ``parts`` consecutive equal parts of the valid samples."""
    count = np.count_nonzero(valid, axis=-1)[..., None]
    rank = np.cumsum(valid, axis=-1) - 1
    part = np.where(valid, (rank * parts) // np.maximum(count, 1), -1)
    in_part = part[..., None, :] == np.arange(parts)[:, None]
    high = np.where(in_part, z[..., None, :], -np.inf).max(axis=-1)
    low = np.where(in_part, z[..., None, :], np.inf).min(axis=-1)
    ptv = np.where(np.isfinite(high), high - low, -np.inf)
    return ptv.max(axis=-1)


def _high_spot_count(above, valid):
    prev = _previous_valid(valid)
    prev_above = np.take_along_axis(above, np.maximum(prev, 0), axis=-1) & (prev >= 0)
    return np.count_nonzero(above & ~prev_above, axis=-1)


def roughness_indicators(z, *, parts: int = 5, hsc_level: float = 0.0):
    """``Ra, Rq, Rt, Ry, HSC`` of deviation profiles (see the module docstring).

    Parameters
    ----------
    z : array_like, shape (..., n)
        Deviations, metres; ``NaN`` marks samples not in the profile.
    parts : int
        Sampling lengths for ``Ry``.
    hsc_level : float
        Level above the mean line, metres, for ``HSC``.

    Returns
    -------
    ndarray, shape (..., 5)
        ``Ra, Rq, Rt, Ry`` in metres and ``HSC`` (a count); ``NaN`` for
        profiles with fewer than two samples.
    """
    z = np.asarray(z, float)
    valid = np.isfinite(z)
    count = np.count_nonzero(valid, axis=-1)
    zz = np.where(valid, z, 0.0)
    n = np.maximum(count, 1)
    mean = zz.sum(axis=-1) / n
    dev = np.where(valid, z - mean[..., None], 0.0)
    out = np.empty(z.shape[:-1] + (5,))
    out[..., 0] = np.abs(dev).sum(axis=-1) / n
    out[..., 1] = np.sqrt((dev * dev).sum(axis=-1) / n)
    out[..., 2] = np.where(valid, z, -np.inf).max(axis=-1) - np.where(valid, z, np.inf).min(axis=-1)
    out[..., 3] = _part_peak_to_valley(zz, valid, parts)
    out[..., 4] = _high_spot_count(valid & (dev > hsc_level), valid)
    out[count < 2] = np.nan
    return out


def scan_indicators(points, valid, *, window: int | None = None, invalid: str = "bridge",
                    min_chord: float = 1e-3, degenerate: str = "nan", parts: int = 5,
                    hsc_level: float = 0.0):
    """``U, P, C, Ra, Rq, Rt, Ry, HSC`` (:data:`INDICATORS`) of scan profiles.

    Parameters
    ----------
    points : array_like, shape (..., n, 2)
        All beams' points in beam order, metres.
    valid : array_like of bool, shape (..., n)
    window : int, optional
        Compute on disjoint windows of ``window`` beams and return the mean
        over the windows whose U is defined (the paper's remedy for long
        chords and 360-degree scans).
    invalid, min_chord, degenerate
        See :func:`unevenness`.
    parts, hsc_level
        See :func:`roughness_indicators`.

    Returns
    -------
    ndarray, shape (..., 8)
        Degenerate profiles are ``NaN`` (U follows ``degenerate``).
    """
    p, v = np.asarray(points, float), np.asarray(valid, bool)
    if window is not None:
        p, v = window_views(p, v, window)
    P, C, count = polyline_chord(p, v, invalid=invalid)
    U = _ratio(P, C, count, min_chord, degenerate)
    out = np.empty(P.shape + (len(INDICATORS),))
    out[..., 0], out[..., 1], out[..., 2] = U, P, C
    out[..., 3:] = roughness_indicators(profile_deviation(p, v), parts=parts, hsc_level=hsc_level)
    out[~np.isfinite(U), 3:] = np.nan
    if window is None:
        return out
    defined = np.isfinite(out[..., :1])
    with np.errstate(invalid="ignore"):
        return np.where(defined, out, 0.0).sum(axis=-2) / np.count_nonzero(defined, axis=-2)


def laser_scan_profile(scan: LaserScan):
    """All beams' points ``(n, 2)`` (metres) and the validity mask ``(n,)`` of a scan."""
    return scan.points(np.ones(len(scan), bool)), scan.valid()



