"""Benchmark: ``build-map``'s CPU time on a 5,000-scan x 360-beam posed log (one core).

The log is generated with lfcs' own simulator (deterministic, seed 1): a
60 x 40 m hall with 45 pillars of three sizes and 3 unmapped boxes per 100 m²
(:func:`lfcs.simulation.world.make_world`), 20 people walking, a random tour
at 0.5 m/s (:func:`lfcs.simulation.robot.route_poses`), a 359° laser of 360
beams to 30 m at 4 Hz with the paper's noise; the scans are placed with their
true poses plus a 3 cm / 0.01 rad error each (a SLAM-corrected log's poses
are that far off, which splits walls into many faces to merge).

Printed: CPU seconds (``time.process_time``) of the extraction, the
association, the face merge, the fusion and the whole build
(:func:`lfcs.localization.mapbuild.build.build_line_map`), and the straightforward
merge (``tests/mapbuild_reference.py``, every face against every kept face in
scalar Python) on the same faces, with a check that both give the same labels.
Before the association and the merge were vectorised and indexed, the same log
took 14.2 s to associate and 5.6 s to merge (measured once, commit a220fee).
Target (issue 19): the build of a 5,000-scan x 360-beam log in <= 30 s.
Run: ``taskset -c 0 python benchmarks/bench_mapbuild.py [--scans N]``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def hall():
    """The 60 x 40 m hall with pillars (faces with free space outside them)."""
    from lfcs.linemap import LineMap
    from lfcs.simulation.simple import polygon_faces

    parts = [polygon_faces([(0, 0), (60, 0), (60, 40), (0, 40)])]
    for cx in np.arange(5, 60, 7.0):
        for cy in np.arange(5, 40, 7.0):
            h = 0.4 + 0.3 * ((cx + cy) % 3)
            parts.append(polygon_faces([(cx - h, cy - h), (cx + h, cy - h), (cx + h, cy + h),
                                        (cx - h, cy + h)], inward=False))
    s, e, n = (np.concatenate([p[k] for p in parts]) for k in range(3))
    return LineMap.from_faces(s, e, n)


def posed_log(n_scans: int):
    """``(scans, placing poses)``: the simulated scans and their slightly wrong poses."""
    from lfcs.scans.scan import LaserScan
    from lfcs.simulation.people import Crowd
    from lfcs.simulation.robot import LaserSpec, route_poses
    from lfcs.simulation.scanner import scan_ranges
    from lfcs.simulation.world import make_world

    rng = np.random.default_rng(1)
    world = make_world(hall(), clutter=3.0, rng=rng)
    laser = LaserSpec(beams=360, fov=math.radians(359), range_max=30.0)
    poses = route_poses(world, "random", n_scans / 4.0, 0.25, rng, speed=0.5)[:n_scans]
    crowd = Crowd(world, 20, rng)
    ranges = scan_ranges(world, crowd, poses, laser, rng, np.full(len(poses), 5, np.int64), 0.05)
    inc = laser.fov / (laser.beams - 1)
    scans = [LaserScan(r, -laser.fov / 2, inc, 0.0, laser.range_max, k * 0.25)
             for k, r in enumerate(ranges)]
    placing = poses + np.random.default_rng(2).normal(0.0, [0.03, 0.03, 0.01], poses.shape)
    return scans, placing


def cpu(fn, *args):
    t0 = time.process_time()
    out = fn(*args)
    return out, time.process_time() - t0


def main(argv=None) -> int:
    from lfcs.localization.config import PipelineConfig, build_components
    from lfcs.localization.mapbuild.build import FaceAccumulator, build_line_map, place_lines
    from lfcs.localization.mapbuild.fuse import fuse_faces
    from lfcs.localization.mapbuild.logmap import extract_scans
    from lfcs.localization.mapbuild.merge import merge_faces
    from lfcs.plugins.manager import get_plugin_manager, load_registries

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scans", type=int, default=5000)
    ap.add_argument("--no-reference", action="store_true", help="skip the scalar merge")
    args = ap.parse_args(argv)
    scans, poses = posed_log(args.scans)
    comps = build_components(PipelineConfig(), load_registries(get_plugin_manager()))
    lines, t_ext = cpu(extract_scans, scans, [f.obj for f in comps.filters], comps.extractor.obj)
    triples = [(s.stamp, ln, p) for s, ln, p in zip(scans, lines, poses)]

    def associate():
        acc = FaceAccumulator()
        for t, ob, pose in triples:
            if len(ob):
                acc.add(t, *place_lines(ob, pose), ob.n_points, pose[:2])
        return acc

    acc, t_assoc = cpu(associate)
    t, face, rho, alpha, start, end, w, origin = acc.observations()
    label, t_merge = cpu(merge_faces, face, *acc.face_lines(), acc.params)
    linemap, t_fuse = cpu(fuse_faces, t, label, rho, alpha, start, end, w, acc.params, None,
                          origin)
    built, t_build = cpu(build_line_map, triples)
    print(f"log: {len(scans)} scans x {len(scans[0])} beams, {sum(map(len, lines))} lines, "
          f"{acc.n_faces} faces before the merge, {len(np.unique(label))} after, "
          f"{len(built)} kept")
    print(f"cpu s: extract {t_ext:.2f} | associate {t_assoc:.2f} | merge {t_merge:.2f} | "
          f"fuse {t_fuse:.2f} | build_line_map {t_build:.2f} | build-map total "
          f"{t_ext + t_build:.2f} (target <= 30)")
    if not args.no_reference:
        sys.path.insert(0, str(ROOT / "tests"))
        from mapbuild_reference import reference_merge_faces

        ref, t_ref = cpu(reference_merge_faces, face, *acc.face_lines(), acc.params)
        print(f"straightforward merge: {t_ref:.2f} s ({t_ref / max(t_merge, 1e-9):.0f}x the "
              f"indexed one); same labels: {bool(np.array_equal(ref, label))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
