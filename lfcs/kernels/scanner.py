"""Compiled simulation loop (numba): crowd steps and scans of many poses in one call.

``scan_batch`` is the loop behind :func:`lfcs.simulation.scanner.scan_ranges`:
for each scan time it steps the crowd (:func:`lfcs.kernels.crowd.crowd_step`)
and then, for every laser on the robot, takes the crowd's cross-section at
the laser's height, casts the noisy beams (:func:`lfcs.kernels.raycast.cast_culled`)
and applies the range limits, with the arithmetic of
:func:`lfcs.simulation.robot.laser_scan`, so a batch gives the very bytes the
scan-by-scan path gives.  Metres, radians, seconds.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from lfcs.kernels.crowd import cross_section_kernel, crowd_step
from lfcs.kernels.raycast import cast_culled

__all__ = ["scan_batch"]


@njit(cache=True)
def _scan_one(x, y, theta, height, state, centers, radii, seg_s, seg_e, beam0, noisy, rng,
              sigmas, limits, angles, noise, out):
    """One laser's scan from sensor pose ``(x, y, theta)`` into ``out`` (n,)."""
    n = beam0.shape[0]
    m = cross_section_kernel(height, state[0], state[5], state[2], state[4], centers, radii)
    for i in range(n):
        b = beam0[i]
        if noisy:
            b = b + (0.0 + sigmas[0] * rng.standard_normal())
        angles[i] = theta + b
    r = cast_culled(x, y, angles[:n], seg_s, seg_e, centers[:m], radii[:m])
    for i in range(n):
        noise[i] = (0.0 + sigmas[1] * rng.standard_normal()) if noisy else 0.0
    for i in range(n):
        v = r[i] + noise[i]
        out[i] = np.inf if (v > limits[1] or v < limits[0]) else v


@njit(cache=True)
def scan_batch(poses, steps, dt, state, geo, entrances, params, rng, next_id, heights,
               seg_s, seg_e, seg_off, beam0, beam_off, noise_rngs, noisy, sigmas, limits, out):
    """Scans ``out[k]`` from sensor poses ``poses[k]`` (K, 3), each after ``steps[k]``
    crowd steps of ``dt`` seconds, by ``L`` lasers seeing the same crowd.

    Laser ``l`` is at ``heights[l]`` metres, sees the map sides
    ``seg_s/seg_e[seg_off[l]:seg_off[l + 1]]`` and has the beam bearings (sensor
    frame, before noise) ``beam0[beam_off[l]:beam_off[l + 1]]``; its scan goes to
    the same columns of ``out`` (K, beam_off[L]).  When ``noisy[l]``, its generator
    ``noise_rngs[l]`` (a tuple of ``numpy.random.Generator``) draws per scan ``n``
    standard normals for the bearings then ``n`` for the ranges, scaled by
    ``sigmas[l] = (sigma_bearing, sigma_range)`` (the draws and arithmetic of
    ``Generator.normal(0, sigma, n)``); ranges outside ``limits[l] = (range_min,
    range_max)`` become ``inf``.  Crowd ``state``, ``geo``, ``entrances``,
    ``params`` and ``rng`` as in :func:`~lfcs.kernels.crowd.crowd_step`.
    Returns the next free person id.
    """
    P = state[0].shape[0]
    nmax = 0
    for l in range(heights.shape[0]):
        nmax = max(nmax, beam_off[l + 1] - beam_off[l])
    centers, radii = np.empty((2 * P, 2)), np.empty(2 * P)
    angles, noise = np.empty(nmax), np.zeros(nmax)
    for k in range(poses.shape[0]):
        for _ in range(steps[k]):
            next_id = crowd_step(state, dt, geo, entrances, params, rng, next_id)
        for l in range(heights.shape[0]):
            a, b = beam_off[l], beam_off[l + 1]
            _scan_one(poses[k, 0], poses[k, 1], poses[k, 2], heights[l], state, centers,
                      radii, seg_s[seg_off[l]:seg_off[l + 1]], seg_e[seg_off[l]:seg_off[l + 1]],
                      beam0[a:b], noisy[l], noise_rngs[l], sigmas[l], limits[l], angles, noise,
                      out[k, a:b])
    return next_id
