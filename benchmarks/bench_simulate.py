"""Simulated scans per second: 361 beams, a 200-face world with 30 people (one core).

Run: ``taskset -c 0 python benchmarks/bench_simulate.py``.  CPU time
(``time.process_time``) of:

* ray casting alone: the culled kernel (:func:`lfcs.simulation.raycast.cast_rays`)
  and the brute-force one it replaced, fixed world and crowd;
* the whole simulation step, batched (:func:`lfcs.simulation.scanner.scan_ranges`):
  per scan 5 crowd steps (20 Hz odometry, 4 Hz scans), the crowd's cross-section,
  the noisy beams and the range limits -- the figure of issue #12 (>= 20,000 scans/s);
* the same scan by scan from Python (``Crowd.step`` x 5 + ``robot.laser_scan``,
  a :class:`~lfcs.scans.scan.LaserScan` each), the path ``lfcs simulate`` took before
  it was batched;
* the path ``lfcs simulate`` takes (:meth:`lfcs.simulation.scenario.Scenario.streams`,
  batched in chunks): a 120 s random walk at 4 Hz with 20 Hz odometry, 30 people,
  built from its seed (:func:`~lfcs.simulation.scenario.build_scenario`), every event
  made and written to a plain ``.jsonl`` log; and the same without writing.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from lfcs.linemap import LineMap
from lfcs.simulation.simple import polygon_faces
from lfcs.simulation.people import Crowd
from lfcs.simulation.raycast import cast_rays
from lfcs.simulation.robot import LaserSpec, laser_scan
from lfcs.simulation.scanner import scan_ranges
from lfcs.simulation.scenario import build_scenario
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


def poses_on_a_loop(count: int) -> np.ndarray:
    """Sensor poses on a 10 m circle around the room's centre, heading along it."""
    a = np.linspace(0, 2 * np.pi, count, endpoint=False)
    return np.column_stack([20 + 10 * np.cos(a), 20 + 10 * np.sin(a), a + np.pi / 2])


def rate(fn, seconds: float, per_call: int) -> float:
    """Calls of ``fn`` per CPU second times ``per_call``."""
    fn()
    n, t0 = 0, time.process_time()
    while time.process_time() - t0 < seconds:
        fn()
        n += per_call
    return n / (time.process_time() - t0)


def simulate_command_rate(linemap, seconds: float, *, write: bool, walk: float = 120.0):
    """``(scans per CPU second, CPU seconds to build a scenario)`` of ``lfcs simulate``'s
    path (see the module docstring); the rate leaves the building out."""
    from lfcs.io.logs.jsonl_log import jsonl_log_writer

    laser = LaserSpec(height=1.0)
    build = stream = 0.0
    runs = 0
    while stream < seconds or runs < 2:
        t0 = time.process_time()
        scenario = build_scenario(linemap, seed=runs, seconds=walk, people=30)
        t1 = time.process_time()
        with tempfile.TemporaryDirectory() as d, jsonl_log_writer(Path(d) / "s.jsonl") as put:
            for _, event, _ in scenario.streams([laser]):
                if write:
                    put(event)
        if runs:                                # the first run compiles
            build, stream = build + t1 - t0, stream + time.process_time() - t1
        runs += 1
    return (int(walk * laser.rate) + 1) * (runs - 1) / stream, build / (runs - 1)


def main(seconds: float = 3.0) -> dict:
    from lfcs.kernels.raycast import cast_kernel

    rng = np.random.default_rng(0)
    world = make_world(world_200())
    crowd = Crowd(world, 30, rng)
    laser = LaserSpec(height=1.0)
    starts, ends = world.at_height(1.0)
    centers, radii = crowd.at_height(1.0)
    angles = np.linspace(-np.pi / 2, np.pi / 2, 361) + 0.3
    out = {"brute": rate(lambda: cast_kernel(20.0, 20.0, angles, starts, ends, centers, radii),
                         seconds, 1),
           "cast": rate(lambda: cast_rays((20.0, 20.0), angles, starts, ends, centers, radii),
                        seconds, 1)}
    poses = poses_on_a_loop(2000)
    out["batch"] = rate(lambda: scan_ranges(world, crowd, poses, laser, rng, 5, 0.05),
                        seconds, len(poses))

    def one_by_one():
        for p in poses[:200]:
            for _ in range(5):
                crowd.step(0.05)
            laser_scan(world, crowd, p, laser, rng, 0.0)

    out["scan_by_scan"] = rate(one_by_one, seconds, 200)
    out["simulate_events"] = simulate_command_rate(world_200(), seconds, write=False)
    out["simulate_log"] = simulate_command_rate(world_200(), seconds, write=True)
    print(f"world: {len(starts)} faces, {len(radii)} people circles at 1.0 m, 361 beams "
          f"(CPU time, one core)")
    print(f"ray casting only, brute force (before): {out['brute']:,.0f} scans/s")
    print(f"ray casting only, angular culling:      {out['cast']:,.0f} scans/s")
    print(f"whole step, batched (5 crowd steps + noisy scan): {out['batch']:,.0f} scans/s "
          f"(target 20,000)")
    print(f"whole step, scan by scan from Python (LaserScan objects): "
          f"{out['scan_by_scan']:,.0f} scans/s")
    (events, build), (logged, _) = out["simulate_events"], out["simulate_log"]
    print(f"lfcs simulate's path (Scenario.streams, 20 Hz odometry events, batched scans): "
          f"{events:,.0f} scans/s, with the .jsonl log written {logged:,.0f} scans/s "
          f"(+ {build:.2f} s CPU to build the scenario)")
    return out


if __name__ == "__main__":
    main()
