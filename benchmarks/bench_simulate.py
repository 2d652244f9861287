"""Simulated scans per second: 361 beams, a 200-face world with 30 people (one core).

Run: ``taskset -c 0 python benchmarks/bench_simulate.py``.  Prints the ray
casting rate alone (kernel, fixed world) and the whole scan (world at the
laser height, crowd cross-section, noise, crowd step at 20 Hz odometry).
Target of issue #12: >= 20,000 scans/s.
"""

from __future__ import annotations

import time

import numpy as np

from lfcs.linemap import LineMap
from lfcs.localization.simulate import polygon_faces
from lfcs.simulation.people import Crowd
from lfcs.simulation.raycast import cast_rays
from lfcs.simulation.robot import LaserSpec, laser_scan
from lfcs.simulation.world import make_world


def world_200():
    """A 40 x 40 m room with 49 square pillars: 4 + 49 * 4 = 200 faces."""
    parts = [polygon_faces([(0, 0), (40, 0), (40, 40), (0, 40)])]
    for cx in np.linspace(5, 35, 7):
        for cy in np.linspace(5, 35, 7):
            parts.append(polygon_faces([(cx - .3, cy - .3), (cx + .3, cy - .3), (cx + .3, cy + .3),
                                        (cx - .3, cy + .3)], inward=False))
    s, e, n = (np.concatenate([p[k] for p in parts]) for k in range(3))
    return LineMap.from_faces(s, e, n)


def main(seconds: float = 3.0) -> None:
    rng = np.random.default_rng(0)
    world = make_world(world_200())
    crowd = Crowd(world, 30, rng)
    laser = LaserSpec(height=1.0)
    starts, ends = world.at_height(1.0)
    centers, radii = crowd.at_height(1.0)
    angles = np.linspace(-np.pi / 2, np.pi / 2, 361)
    pose = np.array([20.0, 20.0, 0.3])
    cast_rays(pose[:2], angles, starts, ends, centers, radii)       # compile
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        cast_rays(pose[:2], angles, starts, ends, centers, radii)
        n += 1
    rate_cast = n / (time.perf_counter() - t0)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for _ in range(5):
            crowd.step(0.05)
        laser_scan(world, crowd, pose, laser, rng, 0.0)
        n += 1
    rate_scan = n / (time.perf_counter() - t0)
    print(f"world: {len(starts)} faces, {len(radii)} people circles at 1.0 m, 361 beams")
    print(f"ray casting only: {rate_cast:,.0f} scans/s")
    print(f"whole scan incl. 5 crowd steps (20 Hz odometry, 4 Hz scans): {rate_scan:,.0f} scans/s")


if __name__ == "__main__":
    main()
