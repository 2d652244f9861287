"""Compiled geometry of the per-scan Foxglove scenes of a recording (:mod:`lfcs.io.recording.mcap_writer`).

* ``band_mesh``: a triangle mesh filling each observed line's ``sigmas`` band,
  the compiled twin of :meth:`lfcs.features.ObservedLines.band`;
* ``ellipse_ring``: the ``sigmas`` ellipse of a 2x2 covariance (closed-form
  eigen-decomposition), the twin of :func:`lfcs.noise.covariance_ellipse`
  (same curve, another start point);
* ``match_segments``: matched map faces and the links from each observed
  segment's middle to the closest point of its map face, map frame;
* ``heading_wedge``: the ±2σ heading wedge;

all used by :func:`lfcs.kernels.recording.scan_messages`.

All lengths in metres, angles in radians; point arrays are ``(n, 3)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["band_mesh", "ellipse_ring", "match_segments", "heading_wedge"]


@njit(cache=True)
def band_mesh(rho, alpha, cov, start, end, samples, sigmas):
    """The K bands as a triangle mesh (sensor frame, z = 0).

    Returns ``vertices`` ``(2 K samples, 3)`` -- per line its ``samples``
    outer-edge points then its inner-edge points, as
    :meth:`lfcs.features.ObservedLines.band` -- and ``indices`` (uint32,
    ``6 K (samples - 1)``): two triangles per step along the line.
    """
    k_lines = rho.shape[0]
    vertices = np.zeros((2 * k_lines * samples, 3))
    indices = np.empty(6 * k_lines * (samples - 1), np.uint32)
    m = 0
    for k in range(k_lines):
        ux, uy = math.cos(alpha[k]), math.sin(alpha[k])
        vx, vy = -uy, ux
        a = start[k, 0] * vx + start[k, 1] * vy
        b = end[k, 0] * vx + end[k, 1] * vy
        base = 2 * k * samples
        for i in range(samples):
            s = a + (b - a) * (i / (samples - 1))
            var = cov[k, 0, 0] - 2.0 * s * cov[k, 0, 1] + s * s * cov[k, 1, 1]
            h = sigmas * math.sqrt(max(var, 0.0))
            cx, cy = rho[k] * ux + s * vx, rho[k] * uy + s * vy
            vertices[base + i, 0], vertices[base + i, 1] = cx + h * ux, cy + h * uy
            j = base + samples + i
            vertices[j, 0], vertices[j, 1] = cx - h * ux, cy - h * uy
        for i in range(samples - 1):
            o, n = base + i, base + samples + i     # outer i, inner i
            for v in (o, n, o + 1, n, n + 1, o + 1):
                indices[m] = v
                m += 1
    return vertices, indices


@njit(cache=True)
def ellipse_ring(cxx, cxy, cyy, x, y, z, sigmas, samples):
    """``(samples, 3)`` closed ring of the ``sigmas`` ellipse of ``[[cxx, cxy], [cxy, cyy]]``
    centred at ``(x, y)``, height ``z``; the heading wedge is :func:`heading_wedge`."""
    half_tr = 0.5 * (cxx + cyy)
    root = math.sqrt(0.25 * (cxx - cyy) ** 2 + cxy * cxy)
    big = sigmas * math.sqrt(max(half_tr + root, 0.0))
    small = sigmas * math.sqrt(max(half_tr - root, 0.0))
    phi = 0.5 * math.atan2(2.0 * cxy, cxx - cyy)
    c, s = math.cos(phi), math.sin(phi)
    out = np.empty((samples, 3))
    for i in range(samples):
        t = 2.0 * math.pi * i / (samples - 1)
        a, b = big * math.cos(t), small * math.sin(t)
        out[i, 0], out[i, 1], out[i, 2] = x + c * a - s * b, y + s * a + c * b, z
    return out


@njit(cache=True)
def match_segments(ostart, oend, oi, mi, accepted, want, mstart, mend, laser, z):
    """Points ``(4 n, 3)`` of the n pairs with ``accepted == want``: first the n map
    faces (start, end), then the n links (observed middle in the map frame through
    the ``laser`` pose, closest point of the face)."""
    n = 0
    for p in range(oi.shape[0]):
        if accepted[p] == want:
            n += 1
    out = np.full((4 * n, 3), z)
    c, s = math.cos(laser[2]), math.sin(laser[2])
    j = 0
    for p in range(oi.shape[0]):
        if accepted[p] != want:
            continue
        o, f = oi[p], mi[p]
        mx, my = 0.5 * (ostart[o, 0] + oend[o, 0]), 0.5 * (ostart[o, 1] + oend[o, 1])
        px, py = laser[0] + c * mx - s * my, laser[1] + s * mx + c * my
        ax, ay = mstart[f, 0], mstart[f, 1]
        dx, dy = mend[f, 0] - ax, mend[f, 1] - ay
        den = dx * dx + dy * dy
        u = 0.0 if den <= 0.0 else min(max(((px - ax) * dx + (py - ay) * dy) / den, 0.0), 1.0)
        out[2 * j, 0], out[2 * j, 1] = ax, ay
        out[2 * j + 1, 0], out[2 * j + 1, 1] = mend[f, 0], mend[f, 1]
        out[2 * n + 2 * j, 0], out[2 * n + 2 * j, 1] = px, py
        out[2 * n + 2 * j + 1, 0], out[2 * n + 2 * j + 1, 1] = ax + u * dx, ay + u * dy
        j += 1
    return out


@njit(cache=True)
def heading_wedge(x, y, theta, spread, length):
    """``(4, 3)`` two segments from ``(x, y)`` at headings ``theta -/+ spread``, ``length`` long."""
    out = np.zeros((4, 3))
    for i in range(2):
        a = theta - spread if i == 0 else theta + spread
        out[2 * i, 0], out[2 * i, 1] = x, y
        out[2 * i + 1, 0], out[2 * i + 1, 1] = x + length * math.cos(a), y + length * math.sin(a)
    return out
