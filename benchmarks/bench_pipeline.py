"""Benchmark: scans per second of the whole ``lfcs run`` pipeline.

Filters (the default ``range-gate``), split-and-merge extraction, matching
and the sequential EKF updates, on the scans of the Intel Research Lab log
(``../shared/data/logs/intel.clf.gz``; Haehnel, Freiburg SLAM benchmark),
held in memory so no I/O is timed, against two synthetic maps:

* **100 lines**: the 100 longest lines extracted from the SLAM-corrected
  scans of the same building (``intel-corrected.clf.gz``), placed by their
  corrected poses; the run starts at the first corrected scan, from its
  corrected pose, so scans do match the map;
* **10,000 lines**: the same 100 plus 99 shifted copies 1 km apart -- 9,900
  lines no scan can see, which the spatial index must make (nearly) free.

Target: >= 3,000 scans/s on one core with the 100-line map, and the
10,000-line map within 1.5x of its time.  The process pins itself to CPU 0
(as ``taskset -c 0``).  Run: ``python benchmarks/bench_pipeline.py [--scans N]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
LOG = ROOT.parent / "shared" / "data" / "logs" / "intel.clf.gz"
CORRECTED = LOG.with_name("intel-corrected.clf.gz")
CORRECTED_OFFSET = 976052857.337     # corrected-log time + this = raw-log time (data README)


def load_events(regs, limit, t_start):
    from lfcs.localization.config import PipelineConfig, make_log_reader
    from lfcs.scans.scan import ScanEvent

    _, reader = make_log_reader(PipelineConfig(), regs, LOG)
    events, scans = [], 0
    for ev in reader.read(LOG):
        if ev.t < t_start - 1e-3:
            continue
        if isinstance(ev, ScanEvent):
            if limit and scans >= limit:
                break
            scans += 1
        events.append(ev)
    return events


def synthetic_maps(regs):
    """The 100-line map of the building and its 10,000-line extension.

    The 100 longest lines extracted from the SLAM-corrected scans
    (``intel-corrected.clf.gz``, GMapping poses), placed by their corrected
    poses with free space towards the sensor that saw them.  Also returns the
    corrected pose and the raw-log time of the first corrected scan (where
    the run starts).
    """
    from lfcs.geometry import transform_points
    from lfcs.linemap import LineMap
    from lfcs.localization.config import PipelineConfig, make_log_reader
    from lfcs.scans.scan import ScanEvent

    _, reader = make_log_reader(PipelineConfig(), regs, CORRECTED)
    extractor = regs.extractors.create("split-and-merge")
    starts, ends, origins, first = [], [], [], None
    for ev in reader.read(CORRECTED):
        if not isinstance(ev, ScanEvent):
            continue
        first = first or (ev.t + CORRECTED_OFFSET, ev.odom_pose)
        lines = extractor.extract(ev.scan)
        starts.append(transform_points(lines.start, ev.odom_pose))
        ends.append(transform_points(lines.end, ev.odom_pose))
        origins.append(np.tile(ev.odom_pose[:2], (len(lines), 1)))
    start, end, seen_from = (np.concatenate(v) for v in (starts, ends, origins))
    keep = np.argsort(-np.hypot(*(end - start).T), kind="stable")[:100]
    start, end, seen_from = start[keep], end[keep], seen_from[keep]
    d = end - start
    left = np.stack([-d[:, 1], d[:, 0]], -1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    # free space is on the side of the sensor that saw the line
    left *= np.sign(np.einsum("ij,ij->i", seen_from - start, left))[:, None]
    small = LineMap.from_faces(start, end, left)
    tiles = [LineMap.from_faces(start + (1000.0 * (i % 10 + 1), 1000.0 * (i // 10)),
                                end + (1000.0 * (i % 10 + 1), 1000.0 * (i // 10)), left)
             for i in range(99)]
    return small, LineMap.concatenate([small, *tiles]), first


def time_run(regs, linemap, events, pose0, repeats=3):
    """Best wall time of the whole pipeline over ``events``, and its statistics."""
    from lfcs.localization.config import PipelineConfig
    from lfcs.localization.pipeline import Pipeline

    best, stats = np.inf, None
    for _ in range(repeats):
        pipe = Pipeline.from_config(linemap, PipelineConfig(), regs)
        t0 = time.perf_counter()
        for _rec in pipe.run(events, initial_pose=pose0):
            pass
        best = min(best, time.perf_counter() - t0)
        stats = pipe.stats
    return best, stats


def time_front_end(regs, events):
    """Filters + extraction alone (what the pipeline adds is the rest)."""
    from lfcs.scans.scan import ScanEvent

    gate = regs.scan_filters.create("range-gate")
    extractor = regs.extractors.create("split-and-merge")
    scans = [e.scan for e in events if isinstance(e, ScanEvent)]
    t0 = time.perf_counter()
    for scan in scans:
        extractor.extract(gate.apply(scan))
    return time.perf_counter() - t0


def time_matched_overhead(regs, repeats):
    """Per-scan cost of matching + sequential updates when lines do match.

    A simulated room run (:mod:`lfcs.localization.simulate`): lines are extracted once,
    then only ``matcher.match`` and ``ekf.update_indexed`` are timed, at the
    true poses with a typical covariance.
    """
    from lfcs.localization import simulate as sm
    from lfcs.localization.ekf import line_table, update_indexed
    from lfcs.scans.scan import ScanEvent

    rng = np.random.default_rng(0)
    room = sm.room_map()
    path = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6), (2, 6), (2, 2)], step=0.05)
    events, truth = sm.simulate_log(room, path, sm.drifting_odometry(path, rng=rng), rng=rng)
    extractor = regs.extractors.create("split-and-merge")
    matcher = regs.matchers.create("mahalanobis-nn")
    prepared, table = matcher.prepare(room), line_table(room.rho, room.alpha, room.covariance)
    observed = [extractor.extract(e.scan) for e in events if isinstance(e, ScanEvent)]
    P = np.diag([1e-3, 1e-3, 1e-4])
    best, matched = np.inf, 0
    for _ in range(repeats):
        matched = 0
        t0 = time.perf_counter()
        for obs, pose in zip(observed, truth):
            oi, mi = matcher.match(prepared, obs, pose, P)
            update_indexed(pose, P, obs.rho, obs.alpha, obs.covariance, oi, table, mi,
                           threshold=9.21, precise_first=True)
            matched += len(oi)
        best = min(best, time.perf_counter() - t0)
    return len(observed), matched / len(observed), 1e6 * best / len(observed)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scans", type=int, default=0, help="first N scans (default all)")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    if not (LOG.exists() and CORRECTED.exists()):
        print(f"skipped: {LOG} not available", file=sys.stderr)
        return 0
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    from lfcs.plugins import load_registries

    regs = load_registries()
    small, big, (t_start, pose0) = synthetic_maps(regs)
    events = load_events(regs, args.scans, t_start)
    n_scans = sum(1 for e in events if type(e).__name__ == "ScanEvent")
    time_run(regs, small, events[:200], pose0, 1)        # JIT warm-up (cached kernels)
    t_small, st_small = time_run(regs, small, events, pose0, args.repeats)
    t_big, st_big = time_run(regs, big, events, pose0, args.repeats)
    t_front = min(time_front_end(regs, events) for _ in range(args.repeats))
    print(f"intel log: {n_scans} scans, {st_small.odometry} odometry messages (CPU 0 only)")
    print(f"{len(small):>6}-line map: {n_scans / t_small:8.0f} scans/s "
          f"({1e6 * t_small / n_scans:.1f} us/scan, {st_small.mean_matched:.2f} matched lines/scan)")
    print(f"{len(big):>6}-line map: {n_scans / t_big:8.0f} scans/s "
          f"({1e6 * t_big / n_scans:.1f} us/scan, {st_big.mean_matched:.2f} matched lines/scan)")
    print(f"time ratio 10,000 / 100 lines: {t_big / t_small:.3f} (target <= 1.5)")
    print(f"filters + extraction alone: {1e6 * t_front / n_scans:.1f} us/scan; prediction, "
          f"matching, updates and bookkeeping: {1e6 * (t_small - t_front) / n_scans:.1f} us/scan "
          f"(100 lines), {1e6 * (t_big - t_front) / n_scans:.1f} us/scan (10,000 lines)")
    n_sim, matched, overhead = time_matched_overhead(regs, args.repeats)
    print(f"simulated room, {n_sim} scans, {matched:.2f} matched lines/scan: matching + "
          f"sequential updates {overhead:.1f} us/scan")
    print(f"target >= 3000 scans/s with 100 lines: "
          f"{'met' if n_scans / t_small >= 3000 else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
