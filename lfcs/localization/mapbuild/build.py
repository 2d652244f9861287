"""A line map from laser scans taken at known poses (``lfcs build-map``).

Every scan's extracted lines are placed in the map frame with the sensor
pose (:func:`lfcs.geometry.lines_from_frame`), keeping their orientation:
``u(alpha)`` points from the side the face was seen from into the surface,
so the two faces of a wall never mix.  Repeated observations of one face
are associated greedily, scan after scan, to the face whose current fused
line is

* within ``angle_tolerance`` in orientation (oriented, not modulo pi),
* within ``distance_tolerance`` of both observed endpoints, and
* overlapping the face's observed extent along the line (a gap up to
  ``gap_tolerance``),

taking the candidate with the smallest mean endpoint distance; otherwise the
observation starts a new face.  Faces that came to describe the same wall
(seen in pieces first) are merged at the end by the same test.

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
gives the line through each observation's lever arm, plus a small floor; ``"mean"`` gives ``S / n_indep`` with ``n_indep`` the number of
observations at least ``independent_s`` seconds apart (independent errors),
which made the filter over-confident on the Freiburg logs (see
``docs/localization.md``).  It is carried to the map frame by the Jacobian
of :func:`lfcs.geometry.lines_from_frame`.
The endpoints are the extreme projections of the observed endpoints.  A face
is kept only when observed ``min_observations`` times, ``min_independent``
times independently and at least ``min_length`` metres long: people and
clutter are dropped.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from lfcs.geometry import (
    angle_diff,
    lines_from_frame,
    lines_to_frame,
    normals_from_alpha,
    project_on_line,
    signed_distance,
    transform_points,
    wrap_angle,
)
from lfcs.linemap import LineMap
from lfcs.localization.ekf import sensor_pose

__all__ = ["MapBuildParams", "FaceAccumulator", "place_lines", "build_line_map"]


class MapBuildParams(BaseModel):
    """Association and selection thresholds of the map builder (metres, radians, seconds)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    angle_tolerance: float = Field(0.06, gt=0, le=0.5, description="radians")
    distance_tolerance: float = Field(0.08, gt=0, description="endpoint to face line, metres")
    gap_tolerance: float = Field(0.4, ge=0, description="gap along the face, metres")
    min_segment_length: float = Field(0.25, ge=0, description="shorter observed lines ignored, m")
    min_observations: int = Field(5, ge=1, description="observations to keep a face")
    min_independent: int = Field(2, ge=1, description="independent observations to keep a face")
    min_length: float = Field(0.4, ge=0, description="shortest kept face, metres")
    independent_s: float = Field(5.0, ge=0, description="observations this far apart are "
                                                        "independent, seconds")
    covariance: Literal["observation", "mean"] = Field(
        "observation", description="the face's covariance: the spread of one observation "
        "(pose errors shared by the observations; default) or the spread / independent count")
    pose_sigma_xy: float = Field(0.02, ge=0, description="error of the poses the scans are "
                                 "placed with, shared by all observations of a face, metres")
    pose_sigma_theta: float = Field(0.01, ge=0, description="the same for the heading, radians")
    rho_variance_floor: float = Field(1e-6, gt=0, description="m^2")
    alpha_variance_floor: float = Field(1e-6, gt=0, description="rad^2")


def place_lines(observed, robot_pose, offset=(0.0, 0.0, 0.0)):
    """Observed lines (sensor frame) in the map frame.

    Parameters
    ----------
    observed : lfcs.features.ObservedLines
        K lines of one scan.
    robot_pose : array_like, shape (3,)
        Robot pose in the map (metres, radians).
    offset : array_like, shape (3,)
        Sensor pose on the robot.

    Returns
    -------
    rho, alpha : ndarray, shape (K,)
        Oriented map-frame lines (seen from the sensor's side).
    start, end : ndarray, shape (K, 2)
        Segment endpoints in the map, metres.
    """
    s_pose = sensor_pose(np.asarray(robot_pose, float), offset)[0]
    rho, alpha = lines_from_frame(observed.rho, observed.alpha, s_pose)
    return (rho, alpha, transform_points(observed.start, s_pose),
            transform_points(observed.end, s_pose))


class FaceAccumulator:
    """Observations associated into faces, scan by scan.

    Parameters
    ----------
    params : MapBuildParams, optional
    """

    def __init__(self, params: MapBuildParams | None = None):
        self.params = params or MapBuildParams()
        self._obs = []                    # per scan: (t, face ids, rho, alpha, start, end, w)
        self._rho = np.zeros(0)           # current fused line of each face
        self._alpha = np.zeros(0)
        self._lo = np.zeros(0)            # observed extent along the face, metres
        self._hi = np.zeros(0)
        self._sums = np.zeros((0, 6))     # W, W cx, W cy, W sin a, W cos a, W rho (at ref)
        self._ref = np.zeros((0, 2))      # reference point of each face

    @property
    def n_faces(self) -> int:
        """Faces (associated groups) so far, kept or not."""
        return int(self._rho.shape[0])

    def add(self, t: float, rho, alpha, start, end, weight, origin=None) -> np.ndarray:
        """Associate one scan's map-frame lines; returns their face ids (-1: ignored).

        ``origin`` (2,) is the sensor position in the map (default: each segment's
        midpoint), for the pose-error term of the fused covariance.
        """
        rho, alpha = np.asarray(rho, float), np.asarray(alpha, float)
        start, end = np.asarray(start, float).reshape(-1, 2), np.asarray(end, float).reshape(-1, 2)
        weight = np.asarray(weight, float)
        ids = np.full(rho.shape[0], -1, np.int64)
        long_enough = np.hypot(*(end - start).T) >= self.params.min_segment_length
        for k in np.flatnonzero(long_enough):
            j = self._candidate(alpha[k], start[k], end[k])
            if j < 0:
                j = self._new_face(rho[k], alpha[k], start[k], end[k])
            self._absorb(j, rho[k], alpha[k], start[k], end[k], weight[k])
            ids[k] = j
        org = 0.5 * (start + end) if origin is None else np.broadcast_to(
            np.asarray(origin, float), start.shape)
        self._obs.append((float(t), ids, rho, alpha, start, end, weight, org))
        return ids

    def _candidate(self, alpha, start, end) -> int:
        p = self.params
        if not self.n_faces:
            return -1
        ok = np.abs(angle_diff(self._alpha, alpha)) <= p.angle_tolerance
        d0 = np.abs(signed_distance(start, self._rho, self._alpha))
        d1 = np.abs(signed_distance(end, self._rho, self._alpha))
        ok &= (d0 <= p.distance_tolerance) & (d1 <= p.distance_tolerance)
        s0 = project_on_line(start, self._rho, self._alpha)
        s1 = project_on_line(end, self._rho, self._alpha)
        gap = np.maximum(np.minimum(s0, s1) - self._hi, self._lo - np.maximum(s0, s1))
        ok &= gap <= p.gap_tolerance
        if not ok.any():
            return -1
        cost = np.where(ok, d0 + d1, np.inf)
        return int(np.argmin(cost))

    def _new_face(self, rho, alpha, start, end) -> int:
        j = self.n_faces
        self._rho = np.append(self._rho, rho)
        self._alpha = np.append(self._alpha, alpha)
        s = project_on_line(np.stack([start, end]), rho, alpha)
        self._lo, self._hi = np.append(self._lo, s.min()), np.append(self._hi, s.max())
        self._sums = np.vstack([self._sums, np.zeros(6)])
        self._ref = np.vstack([self._ref, 0.5 * (start + end)])
        return j

    def _absorb(self, j, rho, alpha, start, end, w) -> None:
        """Running weighted means of the face's line (at its reference point)."""
        ref = self._ref[j]
        rho_c = lines_to_frame([rho], [alpha], (ref[0], ref[1], 0.0))[0][0]
        mid = 0.5 * (start + end)
        self._sums[j] += w * np.array([1.0, mid[0], mid[1], math.sin(alpha), math.cos(alpha),
                                       rho_c])
        W, _, _, sa, ca, wr = self._sums[j]
        a = math.atan2(sa, ca)
        r = lines_from_frame([wr / W], [a], (ref[0], ref[1], 0.0))[0][0]
        self._rho[j], self._alpha[j] = r, float(wrap_angle(a))
        s = project_on_line(np.stack([start, end]), r, self._alpha[j])
        self._lo[j] = min(self._lo[j], s.min())
        self._hi[j] = max(self._hi[j], s.max())

    # ------------------------------------------------------------------ output
    def observations(self):
        """All associated observations: ``(t, face, rho, alpha, start, end, weight, origin)``."""
        if not self._obs:
            z, z2 = np.zeros(0), np.zeros((0, 2))
            return z, np.zeros(0, np.int64), z, z, z2, z2, z, z2
        t = np.concatenate([np.full(o[1].shape[0], o[0]) for o in self._obs])
        cols = [np.concatenate([o[i] for o in self._obs]) for i in range(1, 8)]
        keep = cols[0] >= 0
        return (t[keep], *(c[keep] for c in cols))

    def to_linemap(self, meta=None) -> LineMap:
        """The kept faces, fused, as a :class:`~lfcs.linemap.LineMap`."""
        t, face, rho, alpha, start, end, w, origin = self.observations()
        face = _merge_faces(face, self._rho, self._alpha, self._lo, self._hi, self.params)
        return fuse_faces(t, face, rho, alpha, start, end, w, self.params, meta=meta,
                          origin=origin)


def _merge_faces(face, f_rho, f_alpha, lo, hi, p: MapBuildParams) -> np.ndarray:
    """Relabel observations so faces describing one wall share a label."""
    n = f_rho.shape[0]
    if n == 0:
        return face
    counts = np.bincount(face, minlength=n)
    label = np.arange(n)
    order = np.argsort(-counts, kind="stable")
    kept: list[int] = []
    for j in order:
        if counts[j] == 0:
            continue
        target = -1
        for i in kept:
            if abs(float(angle_diff(f_alpha[i], f_alpha[j]))) > p.angle_tolerance:
                continue
            ends = _face_points(f_rho[j], f_alpha[j], lo[j], hi[j])
            d = np.abs(signed_distance(ends, f_rho[i], f_alpha[i]))
            s = project_on_line(ends, f_rho[i], f_alpha[i])
            gap = max(s.min() - hi[i], lo[i] - s.max())
            if d.max() <= p.distance_tolerance and gap <= p.gap_tolerance:
                target = i
                break
        if target < 0:
            kept.append(int(j))
        else:
            label[j] = target
            lo[target], hi[target] = min(lo[target], lo[j]), max(hi[target], hi[j])
    return label[face]


def _face_points(rho, alpha, lo, hi) -> np.ndarray:
    """Points (2, 2) at positions ``lo`` and ``hi`` along an oriented line."""
    u = np.array([math.cos(alpha), math.sin(alpha)])
    v = np.array([-u[1], u[0]])
    return np.stack([rho * u + lo * v, rho * u + hi * v])


def _independent(times, gap: float) -> int:
    """Observations at least ``gap`` seconds after the previous counted one."""
    count, last = 0, -math.inf
    for t in np.sort(times):
        if t - last >= gap:
            count, last = count + 1, t
    return count


def _pose_term(c, a, pose_xy, p: MapBuildParams) -> np.ndarray:
    """Mean covariance (2, 2) of ``(rho_c, alpha)`` due to the placing poses' own error.

    ``rho_c = rho_s + (x - c) . u(a)`` and ``alpha = alpha_s + theta``, so a pose error
    ``(dx, dy, dtheta)`` moves the line by ``J = [[cos a, sin a, (p - c) x u], [0, 0, 1]]``.
    """
    if p.pose_sigma_xy == 0.0 and p.pose_sigma_theta == 0.0:
        return np.zeros((2, 2))
    lever = -(pose_xy[:, 0] - c[0]) * math.sin(a) + (pose_xy[:, 1] - c[1]) * math.cos(a)
    sxy, st = p.pose_sigma_xy ** 2, p.pose_sigma_theta ** 2
    return np.array([[sxy + st * float(np.mean(lever ** 2)), st * float(np.mean(lever))],
                     [st * float(np.mean(lever)), st]])


def _fuse_one(t, rho, alpha, start, end, w, p: MapBuildParams, pose_xy=None):
    """One face's fused ``(start, end, normal, covariance)`` or None when not kept."""
    if pose_xy is None:
        pose_xy = 0.5 * (start + end)
    mid = 0.5 * (start + end)
    W = w.sum()
    c = (w[:, None] * mid).sum(0) / W
    rc, ac = lines_to_frame(rho, alpha, (c[0], c[1], 0.0))
    a = math.atan2(float(w @ np.sin(ac)), float(w @ np.cos(ac)))
    da = angle_diff(ac, a)
    r = float(w @ rc) / W
    dev = np.stack([rc - r, da], 1)
    S = (w[:, None, None] * dev[:, :, None] * dev[:, None, :]).sum(0) / W
    n_ind = _independent(t, p.independent_s)
    if len(t) < p.min_observations or n_ind < p.min_independent:
        return None
    S = S * len(t) / max(len(t) - 1, 1) / (n_ind if p.covariance == "mean" else 1)
    S = S + _pose_term(c, a, pose_xy, p) + np.diag([p.rho_variance_floor,
                                                   p.alpha_variance_floor])
    rho_m, alpha_m = lines_from_frame([r], [a], (c[0], c[1], 0.0))
    rho_m, alpha_m = float(rho_m[0]), float(alpha_m[0])
    J = np.array([[1.0, -c[0] * math.sin(alpha_m) + c[1] * math.cos(alpha_m)], [0.0, 1.0]])
    s = project_on_line(np.concatenate([start, end]), rho_m, alpha_m)
    if s.max() - s.min() < p.min_length:
        return None
    pts = _face_points(rho_m, alpha_m, s.min(), s.max())
    return pts[0], pts[1], normals_from_alpha(np.array([alpha_m]))[0], J @ S @ J.T


def fuse_faces(t, face, rho, alpha, start, end, weight, params: MapBuildParams | None = None,
               meta=None, origin=None) -> LineMap:
    """Fuse labelled observations (see the module docstring) into a map.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Observation times, seconds.
    face : ndarray of int, shape (N,)
        Face label of each observation.
    rho, alpha : ndarray, shape (N,)
        Map-frame oriented lines.
    start, end : ndarray, shape (N, 2)
        Observed segments in the map, metres.
    weight : ndarray, shape (N,)
        Supporting points.
    origin : ndarray, shape (N, 2), optional
        Sensor position of each observation (default: the segment midpoints).
    """
    p = params or MapBuildParams()
    origin = 0.5 * (np.asarray(start) + np.asarray(end)) if origin is None else origin
    rows = []
    for j in np.unique(face):
        m = face == j
        out = _fuse_one(t[m], rho[m], alpha[m], start[m], end[m], weight[m], p, origin[m])
        if out is not None:
            rows.append(out)
    if not rows:
        return LineMap.empty(meta=meta)
    s, e, n, cov = (np.array([r[i] for r in rows]) for i in range(4))
    return LineMap.from_faces(s, e, n, covariance=0.5 * (cov + np.swapaxes(cov, 1, 2)),
                              layer=np.full(len(rows), "scans"), meta=meta)


def build_line_map(scans, params: MapBuildParams | None = None, offset=(0.0, 0.0, 0.0),
                   meta=None) -> LineMap:
    """A line map from ``(t, observed_lines, robot_pose)`` triples.

    Parameters
    ----------
    scans : iterable of (float, ObservedLines, array_like (3,))
        Scan time (s), its extracted lines (sensor frame), robot pose (m, rad).
    params : MapBuildParams, optional
    offset : array_like, shape (3,)
        Sensor pose on the robot.
    """
    acc = FaceAccumulator(params)
    for t, observed, pose in scans:
        if len(observed):
            s_xy = sensor_pose(np.asarray(pose, float), offset)[0][:2]
            acc.add(t, *place_lines(observed, pose, offset), observed.n_points, s_xy)
    return acc.to_linemap(meta=meta)
