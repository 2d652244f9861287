"""Compiled scan-on-map test (the kernel of :func:`lfcs.localization.scan_coverage.map_fit`).

:func:`map_fit_kernel` is the arithmetic of :func:`lfcs.localization.scan_coverage.map_fit_numpy`
in scalars, one point at a time; ``tests/test_scan_coverage.py`` checks them against each other.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["map_fit_kernel"]

STRIDE = 1 << 31


@njit(cache=True)
def map_fit_kernel(r, phi, keys, faces, ox, oy, res, normal, rho, cov, pose, P, noise, weight):
    """Which points lie on a face, which face, and ``sum w n n^T`` of those that do.

    Parameters
    ----------
    r, phi : ndarray, shape (m,)
        Ranges (metres) and bearings (radians) of the valid beams.
    keys, faces : ndarray
        :class:`lfcs.localization.scan_coverage.FaceField` cells and their faces.
    ox, oy, res : float
        Its origin and cell side, metres.
    normal, rho, cov : ndarray
        The faces' normals (F, 2), offsets (F,) and ``(rho, alpha)`` covariances (F, 2, 2).
    pose : ndarray, shape (3,)
        Sensor pose; ``P`` (3, 3) its covariance (zeros: none).
    noise : ndarray, shape (3,)
        ``sigma_range^2``, ``sigma_bearing^2``, ``sigmas^2``.
    weight : float
        Angle increment, radians: a point stands for ``r * weight`` metres of wall.

    Returns
    -------
    hit : ndarray of bool, shape (m,)
    face : ndarray of int64, shape (m,)
    C : ndarray, shape (2, 2)
    """
    m, K, nk = r.shape[0], faces.shape[1], keys.shape[0]
    x, y, th = pose[0], pose[1], pose[2]
    hit = np.zeros(m, np.bool_)
    face = np.full(m, -1, np.int64)
    C = np.zeros((2, 2))
    for i in range(m):
        a = th + phi[i]
        ca, sa = math.cos(a), math.sin(a)
        px, py = x + r[i] * ca, y + r[i] * sa
        col, row = math.floor((px - ox) / res), math.floor((py - oy) / res)
        if col < 0 or row < 0 or col >= STRIDE or row >= STRIDE or nk == 0:
            continue
        q = np.int64(row) * STRIDE + np.int64(col)
        at = min(np.searchsorted(keys, q), nk - 1)
        if keys[at] != q:
            continue
        for k in range(K):
            f = faces[at, k]
            if f < 0:
                break
            nx, ny = normal[f, 0], normal[f, 1]
            if nx * x + ny * y + rho[f] <= 0:                  # seen from behind
                continue
            d = nx * px + ny * py + rho[f]
            c = nx * ca + ny * sa
            var = noise[0] * c * c + r[i] * r[i] * noise[1] * (1.0 - c * c)
            s = -ny * px + nx * py
            var += cov[f, 0, 0] + s * (2.0 * cov[f, 0, 1] + s * cov[f, 1, 1])
            g = -nx * (py - y) + ny * (px - x)
            var += (nx * (nx * P[0, 0] + 2.0 * ny * P[0, 1] + 2.0 * g * P[0, 2])
                    + ny * (ny * P[1, 1] + 2.0 * g * P[1, 2]) + g * g * P[2, 2])
            if d * d <= noise[2] * var:
                hit[i] = True
                face[i] = f
                w = r[i] * weight
                C[0, 0] += w * nx * nx
                C[0, 1] += w * nx * ny
                C[1, 1] += w * ny * ny
                break
    C[1, 0] = C[0, 1]
    return hit, face, C
