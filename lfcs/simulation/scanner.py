"""Many simulated scans at once: the crowd steps and the ray casting in one compiled loop.

:func:`scan_ranges` gives the ranges of ``K`` scans from ``K`` sensor poses,
stepping the crowd between them, without a Python call per scan or per step
(:mod:`lfcs.kernels.scanner`); :func:`scan_ranges_multi` does the same for
several lasers on one robot, all scanning the same crowd at each scan time
(what :func:`lfcs.simulation.robot.simulate_streams` calls chunk by chunk);
:func:`stream_scans` yields :class:`~lfcs.scans.scan.LaserScan` objects chunk
by chunk, holding only one chunk in memory.  All draw the noise in the order of
:func:`lfcs.simulation.robot.laser_scan` (bearing noise, then range noise, per
scan) and use the same arithmetic, so for the same generators they give the
same bytes as scan-by-scan simulation (``tests/test_simulation_scanner.py``).
Metres, radians, seconds.
"""

from __future__ import annotations

import numpy as np

from lfcs.scans.scan import LaserScan

__all__ = ["scan_ranges", "scan_ranges_multi", "stream_scans"]


def _crowd_args(crowd):
    """The crowd's kernel arguments, or those of an empty crowd."""
    if crowd is None or len(crowd) == 0:
        empty = (np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros(0), np.zeros(0),
                 np.zeros((0, 2)), np.zeros(0, np.int64), np.zeros(0, np.int64))
        return empty, _NO_GEO, np.zeros((0, 2)), np.zeros(9), np.random.default_rng(0), 0
    return crowd.kernel_args


#: Walk geometry of an empty world, for a run without people (never read).
_NO_GEO = (np.zeros((0, 2)), np.zeros((0, 2)), np.array([0.0, 0.0, 1.0, 1.0, 1.0]),
           np.zeros(2, np.int64), np.zeros(0, np.int64), 1.0, np.zeros((0, 2)),
           np.zeros((0, 2)), np.zeros(4), np.zeros((1, 1)), np.array([0.0, 0.0, 1.0, 1.0, 1.0]))


def scan_ranges(world, crowd, poses, laser, rng, steps, dt: float) -> np.ndarray:
    """Ranges (K, n) of ``K`` scans of ``laser`` from sensor ``poses`` (K, 3).

    Before scan ``k`` the crowd (or ``None``) takes ``steps[k]`` steps of ``dt``
    seconds; ``rng`` draws the sensor noise (``laser.noise``, none when ``None``).
    Ranges outside ``[range_min, range_max]`` are ``inf``.
    """
    return scan_ranges_multi(world, crowd, poses, [laser], [rng], steps, dt)[0]


def _laser_args(world, lasers, rngs):
    """The kernel's per-laser arrays (see :func:`lfcs.kernels.scanner.scan_batch`)."""
    segs = [world.at_height(laser.height) for laser in lasers]
    beam0 = [-laser.fov / 2 + laser.fov / (laser.beams - 1) * np.arange(laser.beams)
             for laser in lasers]
    offsets = [np.cumsum([0] + [len(a) for a in arrays]).astype(np.int64)
               for arrays in ([s for s, _ in segs], beam0)]
    sigmas = np.array([(0.0, 0.0) if laser.noise is None else
                       (laser.noise.sigma_bearing, laser.noise.sigma_range) for laser in lasers],
                      float).reshape(-1, 2)
    noisy = np.array([laser.noise is not None for laser in lasers], np.int64)
    gens = tuple(r if laser.noise is not None else _NO_NOISE for laser, r in zip(lasers, rngs))
    return (np.array([laser.height for laser in lasers], float),
            np.ascontiguousarray(np.concatenate([s for s, _ in segs]).reshape(-1, 2)),
            np.ascontiguousarray(np.concatenate([e for _, e in segs]).reshape(-1, 2)),
            offsets[0], np.concatenate(beam0), offsets[1], gens, noisy, sigmas,
            np.array([(laser.range_min, laser.range_max) for laser in lasers], float))


#: Stands in for the generator of a laser without noise (never drawn from).
_NO_NOISE = np.random.default_rng(0)


def scan_ranges_multi(world, crowd, poses, lasers, rngs, steps, dt: float) -> list:
    """Ranges of ``K`` scan times from sensor ``poses`` (K, 3) by several lasers on one
    robot, all seeing the same crowd: one array (K, ``lasers[l].beams``) per laser.

    Before scan time ``k`` the crowd (or ``None``) takes ``steps[k]`` steps of
    ``dt`` seconds; ``rngs[l]`` draws laser ``l``'s noise (none when its
    ``noise`` is ``None``), in the order of scan-by-scan simulation (at each
    time laser 0's scan, then laser 1's, ...).  Ranges outside
    ``[range_min, range_max]`` are ``inf``.
    """
    from lfcs.kernels.scanner import scan_batch

    poses = np.ascontiguousarray(np.asarray(poses, float).reshape(-1, 3))
    K = poses.shape[0]
    args = _laser_args(world, lasers, rngs)
    state, geo, entrances, params, crng, next_id = _crowd_args(crowd)
    steps = np.array(np.broadcast_to(np.asarray(steps, np.int64), (K,)))   # a writable copy
    if crowd is None or len(crowd) == 0:
        steps = np.zeros(K, np.int64)
    beam_off = args[5]
    out = np.empty((K, int(beam_off[-1])))
    next_id = scan_batch(poses, steps, float(dt), state, geo, entrances, params, crng, next_id,
                         *args, out)
    if crowd is not None and len(crowd):
        crowd.next_id = next_id
    return [out[:, beam_off[j]:beam_off[j + 1]] for j in range(len(lasers))]


def stream_scans(world, crowd, poses, stamps, laser, rng, steps, dt: float, *, chunk: int = 256):
    """Yield a :class:`LaserScan` per sensor pose (K, 3) at ``stamps`` (K,) seconds,
    simulating ``chunk`` scans per compiled call (see :func:`scan_ranges`)."""
    a0, inc = -laser.fov / 2, laser.fov / (laser.beams - 1)
    steps = np.broadcast_to(np.asarray(steps, np.int64), (len(stamps),))
    for k0 in range(0, len(stamps), chunk):
        ranges = scan_ranges(world, crowd, poses[k0:k0 + chunk], laser, rng,
                             steps[k0:k0 + chunk], dt)
        for r, t in zip(ranges, stamps[k0:k0 + chunk]):
            yield LaserScan(r, a0, inc, laser.range_min, laser.range_max, float(t))
