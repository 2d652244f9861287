"""Benchmark: scans per second of the whole ``lfcs run`` pipeline on a real log, real map.

Filters (the default ``range-gate``), split-and-merge extraction, matching,
the sequential EKF updates and the lost-track monitor with recovery, on the
scans of the raw Intel Research Lab log (``../shared/data/logs/intel.clf.gz``;
Haehnel, Freiburg SLAM benchmark), held in memory so no I/O is timed, run
from its first SLAM-corrected scan at that scan's corrected pose against:

* **the building's line map**: ``--map MAP.json`` (e.g. ``lfcs build-map``'s),
  or by default a quick map made here from the SLAM-corrected scans
  (``intel-corrected.clf.gz``: each scan's lines placed by its corrected
  pose, collinear observations merged; ``tests/log_slices.quick_map``);
* **10,000 lines**: the same plus shifted copies of it 1 km apart that no
  scan can see, which the spatial index must make (nearly) free.

Each matcher (``mahalanobis-nn``, ``jcbb``) is timed with the default config
otherwise.  Targets: >= 3,000 scans/s on one core with >= 4 matched lines per
scan; the big map within 1.5x of the time without global re-localization
(whose one-off index and per-attempt search grow with the map: reported too).  The process pins itself to CPU 0
(as ``taskset -c 0``) and reports its CPU time.  Run: ``python benchmarks/bench_pipeline.py [--scans N]
[--map MAP.json] [--motion NAME]``.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
LOG = ROOT.parent / "shared" / "data" / "logs" / "intel.clf.gz"
CORRECTED = LOG.with_name("intel-corrected.clf.gz")
MATCHERS = ("mahalanobis-nn", "jcbb")


def load(regs, map_path, limit):
    """The map, the raw events from the first corrected scan on, and its corrected pose."""
    sys.path.insert(0, str(ROOT / "tests"))
    from log_slices import corrected_scans, quick_map, raw_slice

    from lfcs.io.maps.mapjson import read_map

    scans = corrected_scans(CORRECTED, math.inf)
    linemap = (read_map(map_path) if map_path else
               quick_map(scans, regs.extractors.create("split-and-merge")))
    events = raw_slice(LOG, scans[0][2], limit or 10 ** 9)
    return linemap, events, scans[0][1]


def shifted_copies(linemap, total=10_000):
    """``linemap`` plus translated copies 1 km apart (never seen), ``total`` lines or more."""
    from lfcs.linemap import LineMap

    copies = max(math.ceil(total / max(len(linemap), 1)) - 1, 1)
    tiles = [LineMap.from_faces(linemap.start + (1000.0 * (i % 10 + 1), 1000.0 * (i // 10)),
                                linemap.end + (1000.0 * (i % 10 + 1), 1000.0 * (i // 10)),
                                linemap.normal, covariance=linemap.covariance)
             for i in range(copies)]
    return LineMap.concatenate([linemap, *tiles])


def time_run(regs, linemap, events, pose0, config, repeats=3):
    """Best CPU time of the whole pipeline over ``events``, its stats and lost scans.

    CPU time of this process (``time.process_time``), not wall time: the
    machine may be shared, and the process is pinned to one core anyway.
    """
    from lfcs.localization.pipeline import Pipeline

    best, stats, lost = np.inf, None, 0
    for _ in range(repeats):
        pipe = Pipeline.from_config(linemap, config, regs)
        t0 = time.process_time()
        lost = sum(rec.lost for rec in pipe.run(events, initial_pose=pose0))
        best = min(best, time.process_time() - t0)
        stats = pipe.stats
    return best, stats, lost


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scans", type=int, default=0, help="first N scans (default all)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--map", default=None, help="line map JSON (default: a quick map)")
    parser.add_argument("--motion", default=None, help="motion model name (default: config's)")
    args = parser.parse_args(argv)
    if not (LOG.exists() and CORRECTED.exists()):
        print(f"skipped: {LOG} not available", file=sys.stderr)
        return 0
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    from lfcs.localization.config import PipelineConfig
    from lfcs.plugins.manager import load_registries

    regs = load_registries()
    linemap, events, pose0 = load(regs, args.map, args.scans)
    big = shifted_copies(linemap)
    n_scans = sum(1 for e in events if type(e).__name__ == "ScanEvent")
    print(f"intel log: {n_scans} scans from the first corrected one; map: {len(linemap)} lines "
          f"({'--map ' + args.map if args.map else 'quick map of the corrected scans'}); "
          f"CPU 0 only")
    for name in MATCHERS:
        cfg = {"matcher": {"name": name}}
        if args.motion:
            cfg["motion"] = {"name": args.motion}
        config = PipelineConfig(**cfg)
        time_run(regs, linemap, events[:400], pose0, config, 1)        # JIT warm-up
        t, st, lost = time_run(regs, linemap, events, pose0, config, args.repeats)
        t_big, _, _ = time_run(regs, big, events, pose0, config, args.repeats)
        local = config.model_copy(update={"recovery": config.recovery.model_copy(
            update={"relocalize": False})})
        t_loc, _, _ = time_run(regs, linemap, events, pose0, local, args.repeats)
        t_big_loc, _, _ = time_run(regs, big, events, pose0, local, args.repeats)
        rate = n_scans / t
        print(f"{name:>15}: {rate:6.0f} scans/s ({1e6 * t / n_scans:5.1f} us/scan), "
              f"{st.mean_matched:.2f} matched lines/scan, {lost} lost scans "
              f"(target >= 3000 scans/s with >= 4 lines: "
              f"{'met' if rate >= 3000 and st.mean_matched >= 4 else 'NOT met'})")
        print(f"{'':>15}  {len(big)}-line map: {n_scans / t_big:6.0f} scans/s (x{t_big / t:.2f}); "
              f"without global re-localization {n_scans / t_loc:6.0f} vs {n_scans / t_big_loc:6.0f} "
              f"scans/s (x{t_big_loc / t_loc:.2f}, target <= 1.5: "
              f"{'met' if t_big_loc / t_loc <= 1.5 else 'NOT met'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
