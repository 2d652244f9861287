"""Compiled simulation loop (numba): crowd steps and scans of many poses in one call.

``scan_batch`` is the loop behind :func:`lfcs.simulation.scanner.scan_ranges`:
for each scan it steps the crowd (:func:`lfcs.kernels.crowd.crowd_step`), takes
the crowd's cross-section at the laser height, casts the noisy beams
(:func:`lfcs.kernels.raycast.cast_culled`) and applies the range limits, with
the arithmetic of :func:`lfcs.simulation.robot.laser_scan`, so a batch gives
the very bytes the scan-by-scan path gives.  Metres, radians, seconds.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from lfcs.kernels.crowd import cross_section_kernel, crowd_step
from lfcs.kernels.raycast import cast_culled

__all__ = ["scan_batch"]


@njit(cache=True)
def scan_batch(poses, steps, dt, state, geo, entrances, params, rng, next_id, height,
               seg_s, seg_e, beam0, noise_rng, sigmas, limits, out):
    """Scans ``out[k]`` (n beams) from sensor poses ``poses[k]`` (K, 3), each after
    ``steps[k]`` crowd steps of ``dt`` seconds.

    ``beam0`` (n,): beam bearings in the sensor frame before noise; ``noise_rng``
    (a ``numpy.random.Generator``, or ``None`` for no noise) draws per scan ``n``
    standard normals for the bearings then ``n`` for the ranges, scaled by
    ``sigmas = (sigma_bearing, sigma_range)`` (the draws and arithmetic of
    ``Generator.normal(0, sigma, n)``); ``limits = (range_min, range_max)``:
    ranges outside become ``inf``.  Crowd ``state``, ``geo``, ``entrances``,
    ``params`` and ``rng`` as in :func:`~lfcs.kernels.crowd.crowd_step`.
    Returns the next free person id.
    """
    n = beam0.shape[0]
    P = state[0].shape[0]
    centers, radii = np.empty((2 * P, 2)), np.empty(2 * P)
    angles, noise = np.empty(n), np.zeros(n)
    for k in range(poses.shape[0]):
        for _ in range(steps[k]):
            next_id = crowd_step(state, dt, geo, entrances, params, rng, next_id)
        m = cross_section_kernel(height, state[0], state[5], state[2], state[4], centers, radii)
        for i in range(n):
            b = beam0[i]
            if noise_rng is not None:
                b = b + (0.0 + sigmas[0] * noise_rng.standard_normal())
            angles[i] = poses[k, 2] + b
        r = cast_culled(poses[k, 0], poses[k, 1], angles, seg_s, seg_e, centers[:m], radii[:m])
        if noise_rng is not None:
            for i in range(n):
                noise[i] = 0.0 + sigmas[1] * noise_rng.standard_normal()
        for i in range(n):
            x = r[i] + noise[i]
            out[k, i] = np.inf if (x > limits[1] or x < limits[0]) else x
    return next_id
