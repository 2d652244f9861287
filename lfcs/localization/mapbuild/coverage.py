"""How much of a log a line map explains: the fraction of scan points on a face (pure).

A scan point is *on the map* when it lies within ``n_sigma`` standard
deviations of a face segment that faces the sensor (the sensor on the
face's free side).  The standard deviation across the face is that of the
point (the polar noise model, :func:`lfcs.noise.point_covariances`, across
the face's normal) and of the face's own line at that place (its ``(rho,
alpha)`` covariance), combined.  Faces are found through a uniform grid of
cells (each face registered in the cells it crosses, each point looking at
its cell's 3 x 3 neighbourhood), so the cost grows with the points, not
with points x faces.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lfcs.noise import PAPER_NOISE, PolarNoise, point_covariances

__all__ = ["Coverage", "points_on_map", "scan_coverage"]


class Coverage(NamedTuple):
    """``overall`` fraction of the points on the map, its ``scan_median`` over the scans,
    ``per_scan`` (S,) fractions (NaN for a scan without points) and ``points`` counted."""

    overall: float
    scan_median: float
    per_scan: np.ndarray
    points: int


def _grid(linemap, cell: float):
    """CSR index ``(origin, shape, ptr, faces)`` of the faces crossing each cell."""
    lo = np.minimum(linemap.start, linemap.end).min(0) - 2 * cell
    hi = np.maximum(linemap.start, linemap.end).max(0) + 2 * cell
    shape = np.ceil((hi - lo) / cell).astype(np.int64) + 1
    n = np.maximum(np.ceil(linemap.lengths / (0.5 * cell)).astype(np.int64), 1) + 1
    f = np.repeat(np.arange(len(linemap)), n)
    k = np.arange(f.size) - np.repeat(np.cumsum(n) - n, n)
    u = (k / (n[f] - 1))[:, None]
    pts = linemap.start[f] + u * (linemap.end[f] - linemap.start[f])
    ij = np.floor((pts - lo) / cell).astype(np.int64)
    key = np.unique(ij[:, 0] * shape[1] + ij[:, 1] + f * shape.prod())
    cell_id, face = key % shape.prod(), key // shape.prod()
    order = np.argsort(cell_id, kind="stable")
    ptr = np.zeros(shape.prod() + 1, np.int64)
    np.add.at(ptr, cell_id + 1, 1)
    return lo, shape, np.cumsum(ptr), face[order]


def _pairs(points, lo, shape, ptr, faces, cell):
    """Candidate ``(point, face)`` index pairs: faces in each point's 3 x 3 cells."""
    ij = np.floor((points - lo) / cell).astype(np.int64)
    p_idx, f_idx = [], []
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            i = np.clip(ij[:, 0] + di, 0, shape[0] - 1)
            j = np.clip(ij[:, 1] + dj, 0, shape[1] - 1)
            c = i * shape[1] + j
            cnt = ptr[c + 1] - ptr[c]
            pi = np.repeat(np.arange(points.shape[0]), cnt)
            off = np.arange(pi.size) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            p_idx.append(pi)
            f_idx.append(faces[ptr[c][pi] + off])
    return np.concatenate(p_idx), np.concatenate(f_idx)


def points_on_map(points, point_cov, sensor_xy, linemap, n_sigma: float = 3.0) -> np.ndarray:
    """Whether each point (M,) lies within ``n_sigma`` of a face that faces its sensor.

    Parameters
    ----------
    points : ndarray, shape (M, 2)
        Scan points in the map frame, metres.
    point_cov : ndarray, shape (M, 2, 2)
        Their covariances in the map frame, square metres.
    sensor_xy : ndarray, shape (M, 2)
        The sensor position each point was measured from, metres.
    linemap : LineMap
    n_sigma : float
        Acceptance, standard deviations.
    """
    points = np.asarray(points, float).reshape(-1, 2)
    on = np.zeros(points.shape[0], bool)
    if not len(linemap) or not points.shape[0]:
        return on
    var_face = np.maximum(_face_variance(linemap, linemap.start, np.arange(len(linemap))),
                          _face_variance(linemap, linemap.end, np.arange(len(linemap))))
    sd_max = np.sqrt(np.linalg.eigvalsh(point_cov)[:, -1].max() + var_face.max())
    cell = max(1.0, 4.0 / 3.0 * n_sigma * float(sd_max))
    lo, shape, ptr, faces = _grid(linemap, cell)
    for chunk in np.array_split(np.arange(points.shape[0]), max(1, points.shape[0] // 200_000)):
        pi, fi = _pairs(points[chunk], lo, shape, ptr, faces, cell)
        hit = _within(points[chunk][pi], point_cov[chunk][pi], sensor_xy[chunk][pi], fi,
                      linemap, n_sigma)
        on[chunk[pi[hit]]] = True
    return on


def _within(p, Q, sensor, f, linemap, n_sigma):
    """Pairs (point, face) with the point within ``n_sigma`` of the facing face segment."""
    s, e, nrm = linemap.start[f], linemap.end[f], linemap.normal[f]
    d = e - s
    L2 = np.maximum((d * d).sum(1), 1e-18)
    u = np.clip(((p - s) * d).sum(1) / L2, 0.0, 1.0)
    dist = np.hypot(*(p - (s + u[:, None] * d)).T)
    facing = ((sensor - s) * nrm).sum(1) > 0.0
    var_pt = np.einsum("ni,nij,nj->n", nrm, Q, nrm)
    var_face = _face_variance(linemap, p, f)
    return facing & (dist <= n_sigma * np.sqrt(var_pt + var_face))


def _face_variance(linemap, p, f):
    """Variance (m²) across face ``f`` of its line at points ``p`` (its (rho, alpha)
    covariance carried along the line: ``d = rho - p . u``, ``dd/dalpha = -s``)."""
    C = linemap.covariance[f]
    along = -p[:, 0] * np.sin(linemap.alpha[f]) + p[:, 1] * np.cos(linemap.alpha[f])
    return np.maximum(C[:, 0, 0] - 2 * along * C[:, 0, 1] + along ** 2 * C[:, 1, 1], 0.0)


def scan_coverage(scans, sensor_poses, linemap, noise: PolarNoise = PAPER_NOISE,
                  n_sigma: float = 3.0) -> Coverage:
    """The coverage of a log's scans by ``linemap``.

    Parameters
    ----------
    scans : sequence of LaserScan
        The scans (returns only: finite ranges within the scanner's limits).
    sensor_poses : ndarray, shape (S, 3)
        Sensor pose of each scan in the map, metres and radians.
    linemap : LineMap
    noise : PolarNoise
        The range sensor's noise (default the paper's).
    n_sigma : float
    """
    pts, cov, org, owner = [], [], [], []
    for k, (scan, pose) in enumerate(zip(scans, np.asarray(sensor_poses, float))):
        r = np.asarray(scan.ranges, float)
        ok = scan.valid() & (r < scan.range_max)          # returns, not max-range readings
        r, b = r[ok], scan.bearings[ok]
        c, s = np.cos(pose[2]), np.sin(pose[2])
        R = np.array([[c, -s], [s, c]])
        pts.append(pose[:2] + (np.stack([r * np.cos(b), r * np.sin(b)], 1) @ R.T))
        cov.append(R @ point_covariances(r, b, noise) @ R.T)
        org.append(np.broadcast_to(pose[:2], (r.size, 2)))
        owner.append(np.full(r.size, k))
    if not pts:
        return Coverage(float("nan"), float("nan"), np.zeros(0), 0)
    owner = np.concatenate(owner)
    on = points_on_map(np.concatenate(pts), np.concatenate(cov), np.concatenate(org),
                       linemap, n_sigma)
    total = np.bincount(owner, minlength=len(pts)).astype(float)
    hits = np.bincount(owner, weights=on, minlength=len(pts))
    per_scan = np.where(total > 0, hits / np.maximum(total, 1), np.nan)
    overall = float(on.mean()) if on.size else float("nan")
    median = float(np.nanmedian(per_scan)) if np.isfinite(per_scan).any() else float("nan")
    return Coverage(overall, median, per_scan, int(on.size))
