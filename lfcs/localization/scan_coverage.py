"""How much of a scan lies on the map: coverage, and what the points on the map constrain.

The one place for "scan points within ``sigmas`` std of a facing map face": per scan at one
pose (:func:`map_fit`, what the pipeline's monitor and recovery read) and over a whole log
(:func:`scan_coverage`, the coverage ``lfcs build-map`` prints and keeps in the map's meta).

A scan point *lies on the map* when it is within ``sigmas`` standard deviations of a map face
the sensor faces: its signed distance ``n . p + rho`` (metres, :mod:`lfcs.geometry`) against
the variance of that distance -- the beam's range and bearing noise across the face
(:func:`lfcs.noise.point_covariances`), the face's ``(rho, alpha)`` covariance at the point,
and the pose covariance.  The **coverage** of a scan is the fraction of its valid points that
lie on the map: a pose that explains the walls keeps most of them on faces (people and
clutter aside); an aliased pose explaining one wall, or a map that lacks the room, does not.

What the points on the map **constrain**: each point on face ``f`` pins the position along the
face's normal ``n_f``; weighted by the wall length it stands for (its beam's footprint,
range times the angle increment, metres), ``C = sum_i w_i n_i n_i^T`` (2 x 2, metres of wall).
The smallest eigenvalue of ``C`` is the wall length facing the weakest direction (its
eigenvector): near zero in a corridor, along its axis.

The **coverage of a log** (:func:`scan_coverage`) is the same test of each scan at its
sensor pose, without pose covariance, over its returns (valid ranges below ``range_max``: a
max-range reading hit nothing), with two differences: the distance is to the face *segment*
(``map_fit_numpy(..., to_segment=True)``; the pipeline's :func:`map_fit` takes the face's
line within ``reach`` of the segment) and every face a point could lie on is a candidate
(the field's reach from the largest standard deviation, all faces per cell).  It gives the
fraction of all those points on the map and its median over the scans.

:class:`FaceField` indexes the faces: sparse cells of side ``resolution`` within ``reach`` of
a face, each with the (at most ``K``) nearest faces, so memory grows with wall length, not
with the area a map spans.  Pure numerics; metres and radians.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from lfcs.geometry import segment_lengths
from lfcs.linemap import LineMap
from lfcs.noise import PAPER_NOISE, PolarNoise, point_variance_along

__all__ = ["FaceField", "MapFit", "distance_variance", "map_fit", "map_fit_numpy",
           "weakest_direction", "Coverage", "scan_coverage"]

_STRIDE = 1 << 31


@dataclass(frozen=True)
class FaceField:
    """Sparse cells near the map's opaque faces, with the nearest faces of each.

    Attributes
    ----------
    keys : ndarray of int64, shape (c,)
        Sorted ``row * 2**31 + col`` of the cells (relative to ``origin``).
    faces : ndarray of int64, shape (c, K)
        The nearest faces of each cell, nearest first (``-1``: none).
    origin : tuple of float
        Lower-left corner, metres.
    resolution : float
        Cell side, metres.
    linemap : LineMap
        The faces indexed (the transparent ones removed).
    """

    keys: np.ndarray
    faces: np.ndarray
    origin: tuple
    resolution: float
    linemap: LineMap

    @classmethod
    def build(cls, linemap: LineMap, reach: float = 0.5, resolution: float = 0.1,
              per_cell: int | None = 3) -> "FaceField":
        """Index the opaque faces of ``linemap`` up to ``reach`` metres away, the ``per_cell``
        nearest of each cell (``None``: every face within reach)."""
        lm = linemap.select(~np.asarray(linemap.transparent, bool))
        start, end = np.asarray(lm.start, float), np.asarray(lm.end, float)
        if len(lm) == 0:
            return cls(np.zeros(0, np.int64), np.zeros((0, per_cell or 1), np.int64), (0.0, 0.0),
                       float(resolution), lm)
        r = int(math.ceil(reach / resolution))
        origin = np.minimum(start.min(axis=0), end.min(axis=0)) - (r + 2) * resolution
        count = np.ceil(segment_lengths(start, end) / (0.5 * resolution)).astype(np.int64) + 1
        seg = np.repeat(np.arange(len(lm)), count)
        first = np.repeat(np.cumsum(count) - count, count)
        t = (np.arange(count.sum()) - first) / np.maximum(count[seg] - 1, 1)
        pts = start[seg] + t[:, None] * (end[seg] - start[seg])
        cell = _cell_keys(pts, origin, resolution)
        cell_face = np.unique(np.stack([cell, seg], 1), axis=0)
        dy, dx = np.mgrid[-r:r + 1, -r:r + 1]
        inside = dx * dx + dy * dy <= r * r
        disk, dist = (dy * _STRIDE + dx)[inside], np.hypot(dx, dy)[inside]
        keys = (cell_face[:, :1] + disk[None, :]).ravel()
        face = np.repeat(cell_face[:, 1], len(disk))
        d = np.tile(dist, len(cell_face))
        order = np.lexsort((d, face, keys))                 # per (key, face) the nearest
        keys, face, d = keys[order], face[order], d[order]
        new = np.ones(len(keys), bool)
        new[1:] = (keys[1:] != keys[:-1]) | (face[1:] != face[:-1])
        keys, face, d = keys[new], face[new], d[new]
        order = np.lexsort((d, keys))                       # per key, nearest faces first
        keys, face = keys[order], face[order]
        ukeys, first, counts = np.unique(keys, return_index=True, return_counts=True)
        rank = np.arange(len(keys)) - np.repeat(first, counts)
        per_cell = int(counts.max()) if per_cell is None else per_cell
        table = np.full((len(ukeys), per_cell), -1, np.int64)
        keep = rank < per_cell
        table[np.repeat(np.arange(len(ukeys)), counts)[keep], rank[keep]] = face[keep]
        return cls(ukeys, table, (float(origin[0]), float(origin[1])), float(resolution), lm)

    def candidates(self, points) -> np.ndarray:
        """The nearest faces of the cell of each point (m, 2, map frame): (m, K), ``-1`` none."""
        if len(self.keys) == 0:
            return np.full((len(points), self.faces.shape[1]), -1, np.int64)
        q = _cell_keys(points, self.origin, self.resolution)
        at = np.minimum(np.searchsorted(self.keys, q), len(self.keys) - 1)
        found = (self.keys[at] == q) & (q >= 0)
        return np.where(found[:, None], self.faces[at], -1)


def _cell_keys(pts, origin, resolution):
    col = np.floor((pts[..., 0] - origin[0]) / resolution).astype(np.int64)
    row = np.floor((pts[..., 1] - origin[1]) / resolution).astype(np.int64)
    ok = (col >= 0) & (col < _STRIDE) & (row >= 0) & (row < _STRIDE)
    return np.where(ok, row * _STRIDE + col, -1)


class MapFit(NamedTuple):
    """How a scan at one pose lies on the map (:func:`map_fit`).

    Attributes
    ----------
    coverage : float
        Fraction of the valid points on a face (0 when the scan has none).
    on_map : ndarray of bool, shape (m,)
        Per valid point.
    face : ndarray of int, shape (m,)
        The face each point lies on (index into ``FaceField.linemap``), ``-1`` none.
    constraint : ndarray, shape (2, 2)
        ``sum w_i n_i n_i^T`` over the points on the map, metres of wall.
    """

    coverage: float
    on_map: np.ndarray
    face: np.ndarray
    constraint: np.ndarray


def map_fit(field: FaceField, scan, pose, pose_cov=None, noise: PolarNoise = PAPER_NOISE,
            sigmas: float = 3.0) -> MapFit:
    """:func:`map_fit_numpy` in the compiled :func:`lfcs.kernels.mapfit.map_fit_kernel`."""
    valid = scan.valid()
    r, phi = np.asarray(scan.ranges, float)[valid], scan.bearings[valid]
    if len(r) == 0:
        return MapFit(0.0, np.zeros(0, bool), np.zeros(0, np.int64), np.zeros((2, 2)))
    lm = field.linemap
    P = np.zeros((3, 3)) if pose_cov is None else np.asarray(pose_cov, float)
    settings = np.array([noise.sigma_range ** 2, noise.sigma_bearing ** 2, sigmas * sigmas])
    hit, face, C = _kernel()(r, phi, field.keys, field.faces, field.origin[0], field.origin[1],
                             field.resolution, lm.normal, lm.rho, lm.covariance,
                             np.asarray(pose, float), P, settings, abs(scan.angle_increment))
    return MapFit(float(hit.mean()), hit, face, C)


@functools.cache
def _kernel():
    """:func:`lfcs.kernels.mapfit.map_fit_kernel`, imported (with numba) on first use."""
    from lfcs.kernels.mapfit import map_fit_kernel

    return map_fit_kernel


def map_fit_numpy(field: FaceField, scan, pose, pose_cov=None, noise: PolarNoise = PAPER_NOISE,
                  sigmas: float = 3.0, to_segment: bool = False) -> MapFit:
    """Which of ``scan``'s points lie within ``sigmas`` std of a face at sensor ``pose``.

    Parameters
    ----------
    field : FaceField
    scan : LaserScan
        Its valid beams are the points (sensor frame).
    pose : array_like, shape (3,)
        Sensor pose in the map, metres and radians.
    pose_cov : array_like, shape (3, 3), optional
        Its covariance (default: none).
    noise : PolarNoise
    sigmas : float
    to_segment : bool
        Measure a point's distance to the face segment (what :func:`scan_coverage` counts),
        not to the face's line near it (:func:`map_fit`, the pipeline's test).

    Returns
    -------
    MapFit
    """
    valid = scan.valid()
    r, phi = np.asarray(scan.ranges, float)[valid], scan.bearings[valid]
    m = len(r)
    if m == 0:
        return MapFit(0.0, np.zeros(0, bool), np.zeros(0, np.int64), np.zeros((2, 2)))
    x, y, th = (float(v) for v in pose)
    ang = th + phi
    pw = np.stack([x + r * np.cos(ang), y + r * np.sin(ang)], 1)
    cand = field.candidates(pw)                                       # (m, K)
    lm = field.linemap
    f = np.maximum(cand, 0)
    nx, ny = lm.normal[f, 0], lm.normal[f, 1]                          # (m, K)
    rho = lm.rho[f]
    dist = nx * pw[:, None, 0] + ny * pw[:, None, 1] + rho             # signed, free side > 0
    if to_segment:
        dist = _segment_distance(lm, f, pw)
    facing = nx * x + ny * y + rho > 0
    var = distance_variance(lm, f, nx, ny, r, ang, pw, pose, pose_cov, noise)
    ok = (cand >= 0) & facing & (dist * dist <= sigmas * sigmas * var)
    hit = ok.any(axis=1)
    best = np.argmax(ok, axis=1)
    rows = np.arange(m)
    face = np.where(hit, cand[rows, best], -1)
    nh = np.stack([nx[rows, best], ny[rows, best]], 1)[hit]
    w = (r * abs(scan.angle_increment))[hit]
    C = (nh * w[:, None]).T @ nh
    return MapFit(float(hit.mean()), hit, face, C)


def _segment_distance(lm, f, pw):
    """Distance (m, K) of each point (m, 2) to each candidate face's segment, metres."""
    s, d = lm.start[f], lm.end[f] - lm.start[f]                       # (m, K, 2)
    rel = pw[:, None, :] - s
    u = np.clip((rel * d).sum(-1) / np.maximum((d * d).sum(-1), 1e-18), 0.0, 1.0)
    return np.hypot(*np.moveaxis(rel - u[..., None] * d, -1, 0))


def distance_variance(lm, f, nx, ny, r, ang, pw, pose, pose_cov, noise):
    """Variance of each scan point's signed distance to each candidate face.

    Parameters
    ----------
    lm : LineMap
    f : ndarray of int, shape (m, K)
        Face indices into ``lm``.
    nx, ny : ndarray, shape (m, K)
        Those faces' unit normals.
    r, ang : ndarray, shape (m,)
        The points' ranges (metres) and beam angles in the map frame (radians).
    pw : ndarray, shape (m, 2)
        The points in the map frame, metres.
    pose : array_like, shape (3,)
        Sensor pose, metres and radians.
    pose_cov : array_like, shape (3, 3) or None
    noise : PolarNoise

    Returns
    -------
    ndarray, shape (m, K)
        Square metres: the beam's noise across the face, the face's ``(rho, alpha)``
        covariance at the point and the pose covariance.
    """
    rr = r[:, None]
    var = point_variance_along(rr, nx * np.cos(ang)[:, None] + ny * np.sin(ang)[:, None], noise)
    cov = np.asarray(lm.covariance, float)
    along = -ny * pw[:, None, 0] + nx * pw[:, None, 1]                  # d dist / d alpha
    var += cov[f, 0, 0] + along * (2 * cov[f, 0, 1] + along * cov[f, 1, 1])
    if pose_cov is not None:
        P = np.asarray(pose_cov, float)
        rel = pw - np.asarray(pose[:2], float)
        gt = -nx * rel[:, None, 1] + ny * rel[:, None, 0]                # d dist / d theta
        var += (nx * (nx * P[0, 0] + 2 * ny * P[0, 1] + 2 * gt * P[0, 2])
                + ny * (ny * P[1, 1] + 2 * gt * P[1, 2]) + gt * gt * P[2, 2])
    return var


def weakest_direction(constraint) -> tuple[float, np.ndarray]:
    """The wall length (metres) facing the weakest direction of a constraint, and it (2,)."""
    w, v = np.linalg.eigh(np.asarray(constraint, float))
    return float(max(w[0], 0.0)), v[:, 0]


class Coverage(NamedTuple):
    """The coverage of a log (:func:`scan_coverage`).

    Attributes
    ----------
    overall : float
        Fraction of all the points on the map (NaN without points).
    scan_median : float
        Its median over the scans that have points (NaN when none has).
    per_scan : ndarray, shape (S,)
        Fraction per scan (NaN for a scan without points).
    points : int
        The points counted.
    """

    overall: float
    scan_median: float
    per_scan: np.ndarray
    points: int


def scan_coverage(scans, sensor_poses, linemap: LineMap, noise: PolarNoise = PAPER_NOISE,
                  n_sigma: float = 3.0) -> Coverage:
    """The coverage of a log's scans by ``linemap``: :func:`map_fit` of each at its pose.

    Parameters
    ----------
    scans : sequence of LaserScan
        The scans; their returns count (valid ranges below the scanner's ``range_max``).
    sensor_poses : array_like, shape (S, 3)
        Sensor pose of each scan in the map, metres and radians (no covariance).
    linemap : LineMap
        Its opaque faces are the map (:meth:`FaceField.build`).
    noise : PolarNoise
        The range sensor's noise (default the paper's).
    n_sigma : float
        Acceptance, standard deviations.

    Returns
    -------
    Coverage
    """
    scans = [_returns(scan) for scan in scans]
    reach = _reach(scans, linemap, noise, n_sigma)
    field = FaceField.build(linemap, reach=reach, resolution=reach / 8, per_cell=None)
    hits, totals = [], []
    for scan, pose in zip(scans, np.asarray(sensor_poses, float).reshape(-1, 3)):
        fit = map_fit_numpy(field, scan, pose, None, noise, n_sigma, to_segment=True)
        hits.append(int(np.count_nonzero(fit.on_map)))
        totals.append(len(fit.on_map))
    if not totals:
        return Coverage(float("nan"), float("nan"), np.zeros(0), 0)
    hits, totals = np.array(hits, float), np.array(totals, float)
    per_scan = np.where(totals > 0, hits / np.maximum(totals, 1), np.nan)
    points = int(totals.sum())
    overall = float(hits.sum() / points) if points else float("nan")
    median = float(np.nanmedian(per_scan)) if np.isfinite(per_scan).any() else float("nan")
    return Coverage(overall, median, per_scan, points)


def _reach(scans, linemap, noise, n_sigma) -> float:
    """Metres from a face within which a point can lie within ``n_sigma`` of it: ``n_sigma``
    times the largest std of a point (the longest return) and of a face (at an end), with a
    margin, and at least 1 m."""
    r = max((float(np.nanmax(s.ranges, initial=0.0)) for s in scans), default=0.0)
    var_point = max(noise.sigma_range ** 2, (r * noise.sigma_bearing) ** 2)
    var_face = 0.0
    if len(linemap):
        cov = np.asarray(linemap.covariance, float)
        for end in (linemap.start, linemap.end):
            along = -np.asarray(linemap.normal)[:, 1] * end[:, 0] + linemap.normal[:, 0] * end[:, 1]
            var_face = max(var_face, float(np.max(cov[:, 0, 0] + along * (
                2 * cov[:, 0, 1] + along * cov[:, 1, 1]))))
    return max(1.0, 4.0 / 3.0 * n_sigma * math.sqrt(var_point + max(var_face, 0.0)))


def _returns(scan):
    """``scan`` with its max-range readings invalid (NaN): they hit nothing."""
    r = np.asarray(scan.ranges, float)
    with np.errstate(invalid="ignore"):
        return dataclasses.replace(scan, ranges=np.where(r < scan.range_max, r, np.nan))
