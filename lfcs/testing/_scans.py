"""Conformance checks of line extractors and scan filters."""

from __future__ import annotations

import numpy as np

from lfcs.features import ObservedLines
from lfcs.geometry import angle_diff
from lfcs.scans.scan import LaserScan
from lfcs.testing._base import (check_angle, check_spd, context_kwargs, copy_scan, require,
                                same_scan, scan_list, synthetic_scans)

__all__ = ["check_line_extractor", "check_scan_filter"]


def _check_observed(component, lines, scan: LaserScan, name: str):
    require(component, isinstance(lines, ObservedLines),
           f"{name}: extract() returned {type(lines).__name__}, not ObservedLines")
    k, n_valid = len(lines), int(np.count_nonzero(scan.valid()))
    if k == 0:
        return
    require(component, np.all(np.isfinite(lines.rho)) and np.all(lines.rho >= 0),
           f"{name}: rho must be finite and >= 0 (metres)")
    check_angle(component, lines.alpha, f"{name}: alpha")
    check_spd(component, lines.covariance, f"{name}: (rho, alpha)")
    require(component, np.all(lines.n_points >= 2), f"{name}: a line with fewer than 2 points")
    require(component, lines.n_points.sum() <= n_valid + k,
           f"{name}: lines use {lines.n_points.sum()} points but the scan has {n_valid} "
           "valid beams")
    for end in ("start", "end"):
        pts = getattr(lines, end)
        require(component, np.all(np.isfinite(pts)), f"{name}: {end} not finite")
        off = np.abs(pts[:, 0] * np.cos(lines.alpha) + pts[:, 1] * np.sin(lines.alpha) - lines.rho)
        require(component, np.all(off <= 1e-6 + 1e-9 * lines.rho),
               f"{name}: {end} points are not on their lines (off by {off.max():.3g} m)")


def _same_lines(a: ObservedLines, b: ObservedLines) -> bool:
    fields = ("rho", "alpha", "covariance", "n_points", "start", "end")
    return len(a) == len(b) and all(np.array_equal(getattr(a, f), getattr(b, f)) for f in fields)


def check_line_extractor(component, scans=None, *, expect_wall: bool = True) -> dict:
    """Check a :class:`~lfcs.components.LineExtractor`.

    Parameters
    ----------
    component
        An object with ``extract(scan) -> ObservedLines``.
    scans : dict or list of LaserScan, optional
        Scans to use (default :func:`synthetic_scans`).
    expect_wall : bool
        With the default scans, also require that the noise-free
        ``single-wall`` scan yields its wall (rho 2 m, alpha 0) within 5 cm
        and 0.05 rad.

    Returns
    -------
    dict
        Scan name -> number of lines extracted.
    """
    counts = {}
    extra = context_kwargs(component, "extract")
    for name, scan in scan_list(scans):
        before = copy_scan(scan)
        lines = component.extract(scan, **extra)
        require(component, same_scan(scan, before), f"{name}: extract() modified its input scan")
        _check_observed(component, lines, scan, name)
        again = component.extract(scan, **extra)
        require(component, _same_lines(lines, again),
               f"{name}: two calls gave different lines (not deterministic; seed per call)")
        counts[name] = len(lines)
    if scans is None and expect_wall:
        lines = component.extract(synthetic_scans()["single-wall"], **extra)
        hit = (np.abs(lines.rho - 2.0) < 0.05) & (np.abs(angle_diff(lines.alpha, 0.0)) < 0.05)
        require(component, np.any(hit),
               "single-wall: the wall at rho = 2 m, alpha = 0 was not found")
    if scans is None:
        require(component, counts["no-returns"] == 0,
               "no-returns: lines from a scan without returns")
    return counts


def check_scan_filter(component, scans=None, motion=(0.5, 0.4)) -> dict:
    """Check a :class:`~lfcs.components.ScanFilter`.

    ``apply(scan)`` and ``apply(scan, motion)`` must return a
    :class:`LaserScan` with the input's beam geometry, every beam either NaN
    (rejected) or a positive finite range, without modifying the input, and
    the same result when called twice.

    Returns
    -------
    dict
        Scan name -> beams rejected (NaN in the output) without motion.
    """
    rejected = {}
    for name, scan in scan_list(scans):
        before = copy_scan(scan)
        for m in (None, motion):
            extra = context_kwargs(component, "apply", motion=m)
            out = component.apply(scan, m, **extra) if m is not None else \
                component.apply(scan, **extra)
            label = f"{name} (motion {m})"
            require(component, same_scan(scan, before), f"{label}: apply() modified its input scan")
            require(component, isinstance(out, LaserScan),
                   f"{label}: apply() returned {type(out).__name__}, not LaserScan")
            require(component, len(out) == len(scan) and out.angle_min == scan.angle_min
                   and out.angle_increment == scan.angle_increment,
                   f"{label}: beam geometry changed ({len(scan)} -> {len(out)} beams)")
            r = out.ranges
            require(component, np.all(np.isnan(r) | (np.isfinite(r) & (r > 0))),
                   f"{label}: rejected beams must be NaN (found 0, inf or negative ranges)")
            again = component.apply(scan, m, **extra) if m is not None else \
                component.apply(scan, **extra)
            require(component, same_scan(out, again),
                   f"{label}: two calls differ (not deterministic)")
            if m is None:
                rejected[name] = int(np.count_nonzero(np.isnan(r)))
    return rejected
