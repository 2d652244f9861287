"""Flattening circular arcs and polyline bulges into chords (pure geometry).

Chord counts follow a sagitta tolerance (the largest distance between an arc
and its chords) in the caller's units, with at most :data:`MAX_ARC_STEP` per
chord and at least :data:`MIN_ARC_CHORDS` chords so that door swings stay recognizable
whatever their size and unit, and chord vertices lie exactly
on the arc.  Used by :mod:`lfcs.io.plans.dxf_entities` and the unit check.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["arc_points", "bulge_arcs", "chord_count", "batched_arc_points", "ocs_matrix",
           "max_scale", "quantize", "to_wcs", "MAX_ARC_STEP",
           "MAX_ARC_CHORDS", "MIN_ARC_CHORDS"]

#: Largest angle a chord of a flattened arc spans, radians (so a quarter arc
#: has at least 4 chords whatever the tolerance: door swings stay recognizable).
MAX_ARC_STEP = math.pi / 8

#: Most chords one arc is cut into.
MAX_ARC_CHORDS = 4096

#: Fewest chords one arc is cut into: one chord is a straight line, and the arc (a door
#: swing of 15 degrees within the sagitta, say) could no longer be told from one.
MIN_ARC_CHORDS = 2


def arc_points(center, radius: float, start: float, sweep: float, tol: float) -> np.ndarray:
    """Chord vertices of a circular arc, exactly on the arc.

    Parameters
    ----------
    center : array_like, shape (3,)
        Centre (its z is the arc's elevation).
    radius : float
    start, sweep : float
        Start angle and signed sweep, radians (positive counter-clockwise).
    tol : float
        Largest sagitta (distance chord-arc), same unit as ``radius``.

    Returns
    -------
    ndarray, shape (n + 1, 3)
        ``n`` chords, each spanning at most :data:`MAX_ARC_STEP`.
    """
    n = chord_count(radius, sweep, tol)
    angles = start + sweep * np.linspace(0.0, 1.0, n + 1)
    pts = np.empty((n + 1, 3))
    pts[:, 0] = center[0] + radius * np.cos(angles)
    pts[:, 1] = center[1] + radius * np.sin(angles)
    pts[:, 2] = center[2]
    return pts


def chord_count(radius: float, sweep: float, tol: float) -> int:
    """Chords of an arc of ``radius`` and ``sweep`` (radians) within sagitta ``tol``."""
    step = 2.0 * math.acos(1.0 - tol / radius) if tol < radius else math.pi
    step = min(step, MAX_ARC_STEP)
    return min(max(int(math.ceil(abs(sweep) / step - 1e-12)), MIN_ARC_CHORDS), MAX_ARC_CHORDS)


def batched_arc_points(arcs: np.ndarray, chords: np.ndarray) -> np.ndarray:
    """Chord vertices of many arcs at once, each as :func:`arc_points` gives it.

    Parameters
    ----------
    arcs : ndarray, shape (A, 6)
        ``cx, cy, cz, radius, start, sweep`` (radians).
    chords : ndarray of int, shape (A,)
        Chords per arc (:func:`chord_count`).

    Returns
    -------
    ndarray, shape (sum(chords + 1), 3)
        The vertices of arc 0, then arc 1, ...
    """
    counts = chords + 1
    arc = np.repeat(np.arange(len(arcs)), counts)
    first = np.cumsum(counts) - counts
    k = (np.arange(int(counts.sum())) - first[arc]).astype(float)
    t = k * (1.0 / chords.astype(float))[arc]  # np.linspace(0, 1, n + 1), bit for bit
    t[first + chords] = 1.0
    cx, cy, cz, radius, start, sweep = (arcs[arc, j] for j in range(6))
    angles = start + sweep * t
    pts = np.empty((len(t), 3))
    pts[:, 0] = cx + radius * np.cos(angles)
    pts[:, 1] = cy + radius * np.sin(angles)
    pts[:, 2] = cz
    return pts


def bulge_arcs(points: np.ndarray, bulges: np.ndarray, tol: float) -> np.ndarray:
    """Vertices of a polyline whose segments may be bulged (arcs).

    Parameters
    ----------
    points : ndarray, shape (M, 3)
        Vertices in order (close the polyline by repeating the first).
    bulges : ndarray, shape (M,)
        Bulge of the segment starting at each vertex: ``tan(theta / 4)``,
        theta the included angle, positive counter-clockwise.
    tol : float
        Sagitta tolerance.

    Returns
    -------
    ndarray, shape (K, 3)
        Vertices with the bulged segments flattened; the given vertices are
        kept exactly.
    """
    out = [points[:1]]
    for i in range(len(points) - 1):
        p0, p1, b = points[i], points[i + 1], bulges[i]
        chord = p1[:2] - p0[:2]
        length = math.hypot(chord[0], chord[1])
        if abs(b) < 1e-9 or length == 0.0:  # sagitta b * length / 2: a straight segment
            out.append(points[i + 1:i + 2])
            continue
        theta = 4.0 * math.atan(b)
        radius = length / (2.0 * abs(math.sin(theta / 2.0)))
        left = np.array([-chord[1], chord[0]]) / length
        center = (p0[:2] + p1[:2]) / 2.0 + left * (length / 2.0) / math.tan(theta / 2.0)
        start = math.atan2(p0[1] - center[1], p0[0] - center[0])
        arc = arc_points((center[0], center[1], p0[2]), radius, start, theta, tol)
        arc[-1] = p1
        out.append(arc[1:])
    return np.concatenate(out)


def ocs_matrix(extrusion) -> np.ndarray | None:
    """Rows ux, uy, uz of the OCS of ``extrusion`` (``None`` for +z)."""
    ex = tuple(extrusion)
    if abs(ex[0]) < 1e-12 and abs(ex[1]) < 1e-12 and ex[2] > 0:
        return None
    from ezdxf.math import OCS

    ocs = OCS(extrusion)
    return np.array([tuple(ocs.ux), tuple(ocs.uy), tuple(ocs.uz)])


def max_scale(matrix: np.ndarray) -> float:
    # the spectral norm (np.linalg.norm(m, 2)) straight from the singular values
    return float(np.linalg.svd(matrix[:3, :3], compute_uv=False).max())


def quantize(tol: float) -> float:
    """Largest power of two not above ``tol`` (cache key, keeps the bound)."""
    return 2.0 ** math.floor(math.log2(tol))


def to_wcs(points: np.ndarray, extrusion) -> np.ndarray:
    rows = ocs_matrix(extrusion)
    return points if rows is None else points @ rows
