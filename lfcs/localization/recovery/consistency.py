"""Whether a scan contradicts the map at a pose: beams seen through the faces (pure).

Coverage (:mod:`lfcs.localization.coverage`) says how much of a scan the map *explains*; a
scan the map does not explain is not evidence against the pose by itself -- the map may
lack the room (a map built from part of a log, furniture moved, a wing never driven).
What a wrong pose cannot avoid is **contradiction**: a beam that crosses a map face the
sensor faces (the side the face was seen from) and ends well behind it went through a
wall.  At the right pose only an open door that was shut while mapping does that; at a
pose a fraction of a metre or a few degrees off, the beams near every corner do.

A beam is *seen through* a face when its ray from the sensor crosses the face's segment
(the first face it crosses) and its end point lies beyond the face's line by more than
``sigmas`` standard deviations of its distance to it -- the beam's range and bearing noise,
the face's ``(rho, alpha)`` covariance and the pose covariance, as for the coverage
(:func:`lfcs.localization.coverage.point_face_variance`) -- plus, for a face the sensor is
behind (the back of a wall, whose front the map holds), a wall's thickness: a beam may
end on the unmapped back of a wall, not a wall's thickness beyond its mapped front.  :func:`see_through`
is the fraction of the scan's valid beams seen through a face.  Metres and radians.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lfcs.linemap import LineMap
from lfcs.localization.coverage import point_face_variance
from lfcs.noise import PAPER_NOISE, PolarNoise
from lfcs.simulation.raycast import nearest_segments

__all__ = ["Contradiction", "first_crossings", "see_through"]


class Contradiction(NamedTuple):
    """The beams of one scan against the map at one pose (:func:`see_through`).

    Attributes
    ----------
    fraction : float
        Fraction of the valid beams seen through a face (0 when there are none).
    through : ndarray of bool, shape (m,)
        Per valid beam.
    face : ndarray of int, shape (m,)
        First facing face each beam's ray crosses (index into the map), ``-1`` none.
    """

    fraction: float
    through: np.ndarray
    face: np.ndarray


def first_crossings(origin, angles, ranges, start, end):
    """The first segment (F,) each ray (m,) crosses before its range (metres): index (m,),
    ``-1`` none (:func:`lfcs.simulation.raycast.nearest_segments`; origin (2,), angles in
    the map frame, radians; segments ``start``, ``end`` (F, 2), metres)."""
    d = np.stack([np.cos(angles), np.sin(angles)], 1)
    t, k = nearest_segments(np.asarray(origin, float), d, np.asarray(start, float).reshape(-1, 2),
                            np.asarray(end, float).reshape(-1, 2))
    return np.where(t < np.asarray(ranges, float), k, -1)


def _sides(linemap: LineMap, xy, reach: float, pose_cov, sigmas: float):
    """The opaque faces within ``reach`` m whose side ``xy`` is clearly on: indices (k,) and
    whether the sensor is behind each (k,) -- ``sigmas`` std from the face's line (the line
    at it, the position covariance); a two-sided face is always faced.  A sensor within a
    face's band of uncertainty does not say which side it is on: that face is left out."""
    lm = linemap
    x, y = (float(v) for v in xy)
    nx, ny = lm.normal[:, 0], lm.normal[:, 1]
    dist = nx * x + ny * y + lm.rho
    along = -ny * x + nx * y
    C = lm.covariance
    var = C[:, 0, 0] + along * (2 * C[:, 0, 1] + along * C[:, 1, 1])
    if pose_cov is not None:
        P = np.asarray(pose_cov, float)
        var = var + nx * nx * P[0, 0] + 2 * nx * ny * P[0, 1] + ny * ny * P[1, 1]
    clear = dist * dist > sigmas * sigmas * var
    two = np.asarray(lm.two_sided, bool)
    lo = np.minimum(lm.start, lm.end) - reach
    hi = np.maximum(lm.start, lm.end) + reach
    near = np.all((lo <= (x, y)) & ((x, y) <= hi), axis=1)
    idx = np.flatnonzero((clear | two) & ~np.asarray(lm.transparent, bool) & near)
    return idx, (dist[idx] < 0.0) & ~two[idx]


def see_through(linemap: LineMap, scan, pose, pose_cov=None, noise: PolarNoise = PAPER_NOISE,
                sigmas: float = 3.0, wall_thickness: float = 0.5) -> Contradiction:
    """The beams of ``scan`` seen through a face of ``linemap`` at sensor ``pose``.

    Parameters
    ----------
    linemap : LineMap
    scan : LaserScan
        Its valid beams (sensor frame).
    pose : array_like, shape (3,)
        Sensor pose in the map, metres and radians.
    pose_cov : array_like, shape (3, 3), optional
        Its covariance (default none).
    noise : PolarNoise
    sigmas : float
        Standard deviations behind the face a beam must end to count.
    wall_thickness : float
        A face seen from behind (the sensor on its back, e.g. in a room the map lacks on
        the other side of the wall) is crossed when the beam ends this much further
        (metres): the beam went through the whole wall, not to its unmapped back.

    Returns
    -------
    Contradiction
    """
    valid = scan.valid()
    r, phi = np.asarray(scan.ranges, float)[valid], scan.bearings[valid]
    none = np.full(len(r), -1, np.int64)
    if len(r) == 0:
        return Contradiction(0.0, np.zeros(0, bool), none)
    x, y, th = (float(v) for v in pose)
    faces, back = _sides(linemap, (x, y), float(r.max()), pose_cov, sigmas)
    if len(faces) == 0:
        return Contradiction(0.0, np.zeros(len(r), bool), none)
    ang = th + phi
    k = first_crossings((x, y), ang, r, linemap.start[faces], linemap.end[faces])
    face = np.where(k >= 0, faces[np.maximum(k, 0)], -1)
    f = np.maximum(face, 0)[:, None]
    pw = np.stack([x + r * np.cos(ang), y + r * np.sin(ang)], 1)
    nx, ny = linemap.normal[f, 0], linemap.normal[f, 1]
    beyond = np.abs(nx[:, 0] * pw[:, 0] + ny[:, 0] * pw[:, 1] + linemap.rho[f[:, 0]])
    var = point_face_variance(linemap, f, nx, ny, r, ang, pw, (x, y, th), pose_cov, noise)[:, 0]
    margin = np.where(back[np.maximum(k, 0)], wall_thickness, 0.0)
    through = (face >= 0) & (beyond > margin + sigmas * np.sqrt(var))
    return Contradiction(float(through.mean()), through, face)
