"""A line map from laser scans taken at known poses (``lfcs build-map``).

Every scan's extracted lines are placed in the map frame with the sensor
pose (:func:`lfcs.geometry.lines_from_frame`), keeping their orientation:
``u(alpha)`` points from the side the face was seen from into the surface,
so the two faces of a wall never mix.  Each scan's observations are
associated at once (vectorised over the scan's lines and the faces so far)
to the face whose current fused line is

* within ``angle_tolerance`` in orientation (oriented, not modulo pi),
* within ``distance_tolerance`` of both observed endpoints, and
* overlapping the face's observed extent along the line (a gap up to
  ``gap_tolerance``),

taking the candidate with the smallest summed endpoint distance; otherwise
the observation starts a new face.  Faces that came to describe the same
wall (seen in pieces first) are merged at the end by the same test
(:mod:`lfcs.localization.mapbuild.merge`, indexed by orientation).  The
fusion into one oriented line with its covariance, and the geometric
support rule that decides which faces are kept, are in
:mod:`lfcs.localization.mapbuild.fuse`.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from lfcs.geometry import (
    angle_diff,
    lines_from_frame,
    project_on_line,
    signed_distance,
    transform_points,
)
from lfcs.linemap import LineMap
from lfcs.localization.ekf import sensor_pose

__all__ = ["MapBuildParams", "FaceAccumulator", "place_lines", "build_line_map"]


class MapBuildParams(BaseModel):
    """Association and selection thresholds of the map builder (metres, radians).

    Support is geometric, never counted in scans or seconds: a face is kept
    when the sensor positions that observed it span ``min_baseline`` metres
    (the diagonal of their extent along and across the face) or its viewing
    directions span ``min_view_angle`` radians, and it is ``min_length`` long.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    angle_tolerance: float = Field(0.06, gt=0, le=0.5, description="radians")
    distance_tolerance: float = Field(0.08, gt=0, description="endpoint to face line, metres")
    gap_tolerance: float = Field(0.4, ge=0, description="gap along the face, metres")
    min_segment_length: float = Field(0.25, ge=0, description="shorter observed lines ignored, m")
    min_baseline: float = Field(0.25, ge=0, description="spread of the sensor positions that "
                                "observed a face, needed to keep it, metres")
    min_view_angle: float = Field(0.17, ge=0, description="or spread of the directions the face "
                                  "was seen from (at its centre), radians")
    min_length: float = Field(0.4, ge=0, description="shortest kept face, metres")
    covariance: Literal["observation", "mean"] = Field(
        "observation", description="the face's covariance: the spread of one observation "
        "(pose errors shared by the observations; default) or the spread / distinct viewpoints")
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

    _COLUMNS = ("rho", "alpha", "lo", "hi", "w", "wx", "wy", "ws", "wc", "wr", "rx", "ry")

    def __init__(self, params: MapBuildParams | None = None):
        self.params = params or MapBuildParams()
        self._obs = []                    # per scan: (t, face ids, rho, alpha, start, end, w, org)
        self._n = 0
        # per face: fused line, extent along it (m), running sums at its reference point
        self._f = {k: np.zeros(64) for k in self._COLUMNS}

    @property
    def n_faces(self) -> int:
        """Faces (associated groups) so far, kept or not."""
        return self._n

    def face_lines(self):
        """``(rho, alpha, lo, hi)`` (F,) of every face so far: fused line and extent, metres."""
        f, n = self._f, self._n
        return f["rho"][:n].copy(), f["alpha"][:n].copy(), f["lo"][:n].copy(), f["hi"][:n].copy()

    def add(self, t: float, rho, alpha, start, end, weight, origin=None) -> np.ndarray:
        """Associate one scan's map-frame lines; returns their face ids (-1: ignored).

        ``origin`` (2,) is the sensor position in the map (default: each segment's
        midpoint), for the support rule and the pose-error term of the fused covariance.
        """
        rho, alpha = np.asarray(rho, float), np.asarray(alpha, float)
        start, end = np.asarray(start, float).reshape(-1, 2), np.asarray(end, float).reshape(-1, 2)
        weight = np.asarray(weight, float)
        ids = np.full(rho.shape[0], -1, np.int64)
        use = np.flatnonzero(np.hypot(*(end - start).T) >= self.params.min_segment_length)
        if use.size:
            j = self._candidates(alpha[use], start[use], end[use])
            new = j < 0
            j[new] = self._new_faces(rho[use][new], alpha[use][new], start[use][new],
                                     end[use][new])
            self._absorb(j, rho[use], alpha[use], start[use], end[use], weight[use])
            ids[use] = j
        org = 0.5 * (start + end) if origin is None else np.broadcast_to(
            np.asarray(origin, float), start.shape)
        self._obs.append((float(t), ids, rho, alpha, start, end, weight, org))
        return ids

    def _candidates(self, alpha, start, end) -> np.ndarray:
        """Best face (K,) of each line, -1 when none passes the association test."""
        p, n, f = self.params, self._n, self._f
        best = np.full(alpha.shape[0], -1, np.int64)
        if not n:
            return best
        k, j = np.nonzero(np.abs(angle_diff(f["alpha"][:n][None, :], alpha[:, None]))
                          <= p.angle_tolerance)
        r, a, lo, hi = f["rho"][j], f["alpha"][j], f["lo"][j], f["hi"][j]
        d0 = np.abs(signed_distance(start[k], r, a))
        d1 = np.abs(signed_distance(end[k], r, a))
        s0, s1 = project_on_line(start[k], r, a), project_on_line(end[k], r, a)
        gap = np.maximum(np.minimum(s0, s1) - hi, lo - np.maximum(s0, s1))
        ok = (d0 <= p.distance_tolerance) & (d1 <= p.distance_tolerance) & (gap <= p.gap_tolerance)
        k, j, cost = k[ok], j[ok], (d0 + d1)[ok]
        order = np.lexsort((j, cost, k))          # per line: cheapest first (lowest id on a tie)
        k, j = k[order], j[order]
        first = np.ones(k.shape, bool)
        first[1:] = k[1:] != k[:-1]
        best[k[first]] = j[first]
        return best

    def _new_faces(self, rho, alpha, start, end) -> np.ndarray:
        m = rho.shape[0]
        ids = np.arange(self._n, self._n + m)
        if self._n + m > self._f["rho"].shape[0]:
            size = max(2 * self._f["rho"].shape[0], self._n + m)
            self._f = {key: np.resize(v, size) for key, v in self._f.items()}
        f = self._f
        f["rho"][ids], f["alpha"][ids] = rho, alpha
        s0, s1 = project_on_line(start, rho, alpha), project_on_line(end, rho, alpha)
        f["lo"][ids], f["hi"][ids] = np.minimum(s0, s1), np.maximum(s0, s1)
        mid = 0.5 * (start + end)
        f["rx"][ids], f["ry"][ids] = mid[:, 0], mid[:, 1]
        for key in ("w", "wx", "wy", "ws", "wc", "wr"):
            f[key][ids] = 0.0
        self._n += m
        return ids

    def _absorb(self, j, rho, alpha, start, end, w) -> None:
        """Running weighted means of the faces' lines (at their reference points)."""
        f = self._f
        ref = np.stack([f["rx"][j], f["ry"][j]], 1)
        rho_c = signed_distance(ref, rho, alpha)        # the line expressed at the reference
        mid = 0.5 * (start + end)
        for key, val in (("w", w), ("wx", w * mid[:, 0]), ("wy", w * mid[:, 1]),
                         ("ws", w * np.sin(alpha)), ("wc", w * np.cos(alpha)), ("wr", w * rho_c)):
            np.add.at(f[key], j, val)
        u = np.unique(j)
        a = np.arctan2(f["ws"][u], f["wc"][u])
        r, a = lines_from_frame(f["wr"][u] / f["w"][u], a, (0.0, 0.0, 0.0))
        f["rho"][u] = r + f["rx"][u] * np.cos(a) + f["ry"][u] * np.sin(a)
        f["alpha"][u] = a
        s0 = project_on_line(start, f["rho"][j], f["alpha"][j])
        s1 = project_on_line(end, f["rho"][j], f["alpha"][j])
        np.minimum.at(f["lo"], j, np.minimum(s0, s1))
        np.maximum.at(f["hi"], j, np.maximum(s0, s1))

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
        from lfcs.localization.mapbuild.fuse import fuse_faces
        from lfcs.localization.mapbuild.merge import merge_faces

        t, face, rho, alpha, start, end, w, origin = self.observations()
        face = merge_faces(face, *self.face_lines(), self.params)
        return fuse_faces(t, face, rho, alpha, start, end, w, self.params, meta=meta,
                          origin=origin)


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
