"""What the map's free space says about a scan: beams that pass through mapped walls.

Coverage (:mod:`lfcs.localization.scan_coverage`) says how much of a scan the map *explains*.
A scan with little on the map is either **off the map** -- the robot drives where the
map has no walls (a map built from part of a log, a new wing), the pose may well be right
-- or **contradicted**: at a wrong pose the beams cross walls the map has and end beyond
them.  A beam *sees through* the map when its end point lies beyond the first opaque face its
ray crosses (on the side away from the sensor, whichever side of the face that is) by more than ``sigmas`` standard deviations of the point's signed distance
to that face (the beam's noise across the face, the face's covariance, the pose
covariance: :func:`lfcs.localization.scan_coverage.distance_variance`).  Beams that cross no
face say nothing, and two kinds of beams through a face say nothing either:

* beams longer than ``max_range``: many scanners report *no return* (a black or specular
  surface, open space) as their maximum range (81.9 m on a SICK LMS), which a log may not
  mark invalid;
* beams through one face only, no longer than ``opening`` metres: a door mapped closed
  (its leaf a face of its own, set back from the wall's) that is open now.  A wrong pose
  moves the scan through several faces, or through long walls.

Pure numerics; metres and radians.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lfcs.geometry import segment_hits, segment_lengths
from lfcs.linemap import LineMap
from lfcs.localization.scan_coverage import distance_variance
from lfcs.noise import PAPER_NOISE, PolarNoise

__all__ = ["SeeThrough", "see_through"]

#: beams x faces tested at once (bounds the memory of one call, ~50 MB)
_BLOCK = 400_000


class SeeThrough(NamedTuple):
    """How a scan's beams cross the map at one pose (:func:`see_through`).

    Attributes
    ----------
    fraction : float
        Fraction of the valid beams that end behind a mapped face (0 with none).
    crossing : float
        Fraction of the valid beams that reach a mapped face (their range at least the
        distance along the ray to the first face).
    through : ndarray of bool, shape (m,)
        Per valid beam.
    """

    fraction: float
    crossing: float
    through: np.ndarray


def see_through(linemap: LineMap, scan, pose, pose_cov=None, noise: PolarNoise = PAPER_NOISE,
                sigmas: float = 3.0, *, max_range: float = np.inf,
                opening: float = 0.0) -> SeeThrough:
    """Which of ``scan``'s beams pass through the opaque faces of ``linemap`` at ``pose``.

    Parameters
    ----------
    linemap : LineMap
        Transparent faces are left out.
    scan : LaserScan
        Its valid beams (sensor frame).
    pose : array_like, shape (3,)
        Sensor pose in the map, metres and radians.
    pose_cov : array_like, shape (3, 3), optional
    noise : PolarNoise
    sigmas : float
        A beam ending more than this many std behind the face it crosses sees through it.
    max_range : float
        Longer beams are no evidence (no-return readings), metres.
    opening : float
        Beams through one face only, no longer than this, are no evidence (a door open
        now), metres (0: every beam counts).

    Returns
    -------
    SeeThrough
    """
    valid = scan.valid()
    r, phi = np.asarray(scan.ranges, float)[valid], scan.bearings[valid]
    if len(r) == 0:
        return SeeThrough(0.0, 0.0, np.zeros(0, bool))
    lm, near = linemap, _near(linemap, pose, float(r.max()))
    if len(near) == 0:
        return SeeThrough(0.0, 0.0, np.zeros(len(r), bool))
    ang = float(pose[2]) + phi
    d = np.stack([np.cos(ang), np.sin(ang)], 1)
    t, face = _first_faces(np.asarray(pose[:2], float), d, lm.start[near], lm.end[near])
    crossed = (face >= 0) & (r >= t)
    through = np.zeros(len(r), bool)
    if crossed.any():
        f = near[face[crossed]][:, None]                      # indices into the whole map
        nx, ny = lm.normal[f, 0], lm.normal[f, 1]
        rc, ac = r[crossed], ang[crossed]
        pw = np.asarray(pose[:2], float) + rc[:, None] * d[crossed]
        rho = lm.rho[f[:, 0]]
        side = np.sign(nx[:, 0] * pose[0] + ny[:, 0] * pose[1] + rho)     # the sensor's side
        dist = side * (nx[:, 0] * pw[:, 0] + ny[:, 0] * pw[:, 1] + rho)   # < 0: beyond it
        var = distance_variance(lm, f, nx, ny, rc, ac, pw, pose, pose_cov, noise)[:, 0]
        through[crossed] = (dist < -sigmas * np.sqrt(var)) & (rc <= max_range)
        seen = np.unique(f[through[crossed], 0])
        if len(seen) == 1 and segment_lengths(lm.start[seen], lm.end[seen])[0] <= opening:
            through[:] = False                  # one door open now: not a contradiction
    return SeeThrough(float(through.mean()), float(crossed.mean()), through)


def _near(lm: LineMap, pose, reach: float) -> np.ndarray:
    """Indices of the opaque faces of ``lm`` with a point within ``reach`` metres of the pose."""
    o = np.asarray(pose[:2], float)
    e = lm.end - lm.start
    length2 = np.maximum(np.einsum("ij,ij->i", e, e), 1e-18)
    u = np.clip(np.einsum("ij,ij->i", o - lm.start, e) / length2, 0.0, 1.0)
    gap = np.linalg.norm(lm.start + u[:, None] * e - o, axis=1)
    return np.flatnonzero((gap <= reach) & ~lm.transparent)


def _first_faces(o, d, starts, ends):
    """Distance (metres, ``inf``: none) to the segment each ray crosses first, and which
    (``-1``: none; index into ``starts``), in blocks of rays."""
    t, face = np.full(d.shape[0], np.inf), np.full(d.shape[0], -1, np.int64)
    step = max(1, _BLOCK // max(len(starts), 1))
    for i in range(0, d.shape[0], step):
        t[i:i + step], face[i:i + step] = segment_hits(o, d[i:i + step], starts, ends)
    return t, face
