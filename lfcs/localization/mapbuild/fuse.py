"""Fusing a face's observations into one line, and which faces are kept (pure, vectorised).

Each face is fused into one oriented line: with ``c`` the weighted centroid
of its observations' midpoints, the lines are expressed at ``c``
(``rho_c = rho - c . u(alpha)``), averaged (weights = supporting points)
and their sample covariance ``S`` of ``(rho_c, alpha)`` is the spread.
The observations share the errors of the poses they were placed with (a
corrected log's poses are a few centimetres off, the same for every
observation of one pass), so by default (``covariance = "observation"``)
the fused line is given the spread of one observation, ``S``, plus the
covariance the placing poses' own error (``pose_sigma_xy``,
``pose_sigma_theta``, shared by all observations, so not averaged down)
gives the line through each observation's lever arm, plus a small floor;
``"mean"`` divides ``S`` by the distinct viewpoints (``1 + baseline //
min_baseline``), which made the filter over-confident on the Freiburg logs
(see ``docs/localization.md``).  It is carried to the map frame by the
Jacobian of :func:`lfcs.geometry.lines_from_frame`.  The endpoints are the
extreme projections of the observed endpoints.

Support is geometric (:func:`viewpoint_spread`): a face is kept when the
sensor positions it was seen from span ``min_baseline`` metres -- the
diagonal of their extent along and across the face -- or the directions it
was seen from (at its centroid) span ``min_view_angle`` radians, and it is
``min_length`` long.  Neither depends on how many scans there are, how
often the log was sampled or how fast the robot drove: a wall passed once
is kept as soon as it was seen from two places 0.25 m apart (the default); a
person standing by a parked robot, or a line seen from one place only, is
not.
"""

from __future__ import annotations

import numpy as np

from lfcs.geometry import angle_diff, normals_from_alpha, project_on_line, wrap_angle
from lfcs.linemap import LineMap
from lfcs.localization.mapbuild.merge import face_points

__all__ = ["fuse_faces", "viewpoint_spread"]


def _groups(face):
    """``order`` sorting observations by face, group ``starts`` and each sorted one's group."""
    order = np.argsort(face, kind="stable")
    f = face[order]
    starts = np.flatnonzero(np.r_[True, f[1:] != f[:-1]])
    g = np.repeat(np.arange(starts.size), np.diff(np.r_[starts, f.size]))
    return order, starts, g


def viewpoint_spread(origin, centre, alpha, starts, g):
    """How widely each face was seen: baseline (G,) metres and view-angle spread (G,) radians.

    Parameters
    ----------
    origin : ndarray, shape (N, 2)
        Sensor position of each observation (sorted by face), metres.
    centre : ndarray, shape (G, 2)
        Each face's centroid, metres.
    alpha : ndarray, shape (G,)
        Each face's orientation (``u`` points into the surface), radians.
    starts : ndarray of int, shape (G,)
        First observation of each face.
    g : ndarray of int, shape (N,)
        Face of each observation.

    Returns
    -------
    baseline : ndarray, shape (G,)
        Diagonal of the sensor positions' extent along and across the face.
    view : ndarray, shape (G,)
        Spread of the directions from the centroid to the sensor positions.
    """
    d = origin - centre[g]
    c, s = np.cos(alpha)[g], np.sin(alpha)[g]
    along, across = -d[:, 0] * s + d[:, 1] * c, d[:, 0] * c + d[:, 1] * s

    def extent(x):
        return np.maximum.reduceat(x, starts) - np.minimum.reduceat(x, starts)

    baseline = np.hypot(extent(along), extent(across))
    view = extent(np.arctan2(along, np.maximum(-across, 1e-9)))
    return baseline, view


def _fused_lines(rho, alpha, mid, w, starts, g):
    """Weighted centroid (G, 2), line at it ``(r, a)`` (G,), deviations ``(dr, da)`` (N,)."""
    W = np.add.reduceat(w, starts)
    c = np.add.reduceat(w[:, None] * mid, starts) / W[:, None]
    rc = rho - c[g, 0] * np.cos(alpha) - c[g, 1] * np.sin(alpha)
    ac = np.asarray(wrap_angle(alpha))
    a = np.arctan2(np.add.reduceat(w * np.sin(ac), starts), np.add.reduceat(w * np.cos(ac), starts))
    r = np.add.reduceat(w * rc, starts) / W
    return c, r, a, rc - r[g], np.asarray(angle_diff(ac, a[g]))


def _spread(dr, da, w, starts, n, n_div):
    """Sample covariance (G, 2, 2) of ``(rho_c, alpha)``, divided by ``n_div``."""
    W = np.add.reduceat(w, starts)
    S = np.empty((starts.size, 2, 2))
    S[:, 0, 0] = np.add.reduceat(w * dr * dr, starts) / W
    S[:, 1, 1] = np.add.reduceat(w * da * da, starts) / W
    S[:, 0, 1] = S[:, 1, 0] = np.add.reduceat(w * dr * da, starts) / W
    return S * (n / np.maximum(n - 1, 1) / n_div)[:, None, None]


def _pose_term(origin, c, a, starts, g, n, p) -> np.ndarray:
    """Mean covariance (G, 2, 2) of ``(rho_c, alpha)`` due to the placing poses' own error.

    ``rho_c = rho_s + (x - c) . u(a)`` and ``alpha = alpha_s + theta``, so a pose error
    ``(dx, dy, dtheta)`` moves the line by ``J = [[cos a, sin a, (p - c) x u], [0, 0, 1]]``.
    """
    lever = (-(origin[:, 0] - c[g, 0]) * np.sin(a[g]) + (origin[:, 1] - c[g, 1]) * np.cos(a[g]))
    m1, m2 = np.add.reduceat(lever, starts) / n, np.add.reduceat(lever ** 2, starts) / n
    sxy, st = p.pose_sigma_xy ** 2, p.pose_sigma_theta ** 2
    P = np.empty((starts.size, 2, 2))
    P[:, 0, 0], P[:, 1, 1] = sxy + st * m2, st
    P[:, 0, 1] = P[:, 1, 0] = st * m1
    return P


def fuse_faces(t, face, rho, alpha, start, end, weight, params, meta=None,
               origin=None) -> LineMap:
    """Fuse labelled observations (see the module docstring) into a map of the kept faces.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Observation times, seconds (not used by the rule: support is geometric).
    face : ndarray of int, shape (N,)
        Face label of each observation.
    rho, alpha : ndarray, shape (N,)
        Map-frame oriented lines.
    start, end : ndarray, shape (N, 2)
        Observed segments in the map, metres.
    weight : ndarray, shape (N,)
        Supporting points.
    params : MapBuildParams
        The support rule and the face covariance (:mod:`lfcs.localization.mapbuild.build`).
    origin : ndarray, shape (N, 2), optional
        Sensor position of each observation (default: the segment midpoints).
    """
    p = params
    face = np.asarray(face, np.int64)
    if not face.size:
        return LineMap.empty(meta=meta)
    start, end = np.asarray(start, float), np.asarray(end, float)
    origin = 0.5 * (start + end) if origin is None else np.asarray(origin, float)
    order, starts, g = _groups(face)
    rho, alpha, w = (np.asarray(x, float)[order] for x in (rho, alpha, weight))
    start, end, origin = start[order], end[order], origin[order]
    c, r, a, dr, da = _fused_lines(rho, alpha, 0.5 * (start + end), w, starts, g)
    n = np.diff(np.r_[starts, face.size]).astype(float)
    baseline, view = viewpoint_spread(origin, c, a, starts, g)
    n_div = 1.0 + baseline // p.min_baseline if (p.covariance == "mean" and p.min_baseline > 0) \
        else np.ones(starts.size)
    S = _spread(dr, da, w, starts, n, n_div) + _pose_term(origin, c, a, starts, g, n, p)
    S[:, 0, 0] += p.rho_variance_floor
    S[:, 1, 1] += p.alpha_variance_floor
    rho_m = r + c[:, 0] * np.cos(a) + c[:, 1] * np.sin(a)
    s = np.minimum(project_on_line(start, rho_m[g], a[g]), project_on_line(end, rho_m[g], a[g]))
    e = np.maximum(project_on_line(start, rho_m[g], a[g]), project_on_line(end, rho_m[g], a[g]))
    lo, hi = np.minimum.reduceat(s, starts), np.maximum.reduceat(e, starts)
    keep = (((baseline >= p.min_baseline) | (view >= p.min_view_angle))
            & (hi - lo >= p.min_length))
    if not keep.any():
        return LineMap.empty(meta=meta)
    J = np.zeros((starts.size, 2, 2))
    J[:, 0, 0] = J[:, 1, 1] = 1.0
    J[:, 0, 1] = -c[:, 0] * np.sin(a) + c[:, 1] * np.cos(a)
    cov = (J @ S @ np.swapaxes(J, 1, 2))[keep]
    pts = face_points(rho_m[keep], a[keep], lo[keep], hi[keep])
    return LineMap.from_faces(pts[:, 0], pts[:, 1], normals_from_alpha(a[keep]),
                              covariance=0.5 * (cov + np.swapaxes(cov, 1, 2)),
                              layer=np.full(int(keep.sum()), "scans"), meta=meta)
