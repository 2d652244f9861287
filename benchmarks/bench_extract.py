"""Benchmark of the split-and-merge extractor: microseconds per scan, one core.

Run ``taskset -c 0 python benchmarks/bench_extract.py`` (``--stride N`` to
time a subset of the intel log).  Prints CPU µs/scan on the intel log's 180-beam
scans (``../shared/data/logs/intel.clf.gz``, every scan, parsing excluded) and
on synthetic 360- and 1,080-beam scans of a furnished room, against the
targets of issue 3 (170 µs and 430 µs, a C++ split-and-merge's figures), and
the lines per scan and points per line over the whole log.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lfcs.io.logs.carmen import iter_carmen  # noqa: E402
from lfcs.scans.extract import SplitMergeParams, extract_lines  # noqa: E402
from lfcs.scans.scan import LaserScan, ScanEvent  # noqa: E402

INTEL = ROOT.parent / "shared" / "data" / "logs" / "intel.clf.gz"


def synthetic_room(n_beams: int, seed: int = 0) -> list[LaserScan]:
    """360 deg scans of a 9 x 6 m room with two boxes, paper noise, 50 poses."""
    rng = np.random.default_rng(seed)
    walls = np.array([[-4.5, -3, 4.5, -3], [4.5, -3, 4.5, 3], [4.5, 3, -4.5, 3], [-4.5, 3, -4.5, -3],
                      [1, 1, 2, 1], [2, 1, 2, 2], [2, 2, 1, 2], [1, 2, 1, 1],
                      [-3, -2, -2, -2], [-2, -2, -2, -1.5], [-2, -1.5, -3, -1.5], [-3, -1.5, -3, -2]])
    inc = 2 * np.pi / n_beams
    phi = -np.pi + inc * np.arange(n_beams)
    scans = []
    for _ in range(50):
        ox, oy = rng.uniform(-3.5, 0.5), rng.uniform(-2.5, 0.5)
        d = np.stack([np.cos(phi), np.sin(phi)], 1)
        a, b = walls[:, :2] - [ox, oy], walls[:, 2:] - walls[:, :2]
        den = d[:, None, 0] * b[None, :, 1] - d[:, None, 1] * b[None, :, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (a[None, :, 0] * b[None, :, 1] - a[None, :, 1] * b[None, :, 0]) / den
            u = (a[None, :, 0] * d[:, None, 1] - a[None, :, 1] * d[:, None, 0]) / den
        t = np.where((t > 0) & (u >= 0) & (u <= 1), t, np.inf).min(1)
        r = t + rng.normal(0, 0.026, n_beams)
        scans.append(LaserScan(r, -np.pi, inc, 0.0, 30.0))
    return scans


def time_per_scan(scans, params, repeat: int = 3) -> tuple[float, float]:
    """Best-of-``repeat`` mean CPU and wall-clock microseconds per scan.

    CPU time (this process only) is robust to other processes on a shared
    machine; wall-clock time includes the time the process waited for the core.
    """
    cpu = wall = np.inf
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        for scan in scans:
            extract_lines(scan, params)
        cpu = min(cpu, (time.process_time() - c0) / len(scans))
        wall = min(wall, (time.perf_counter() - w0) / len(scans))
    return cpu * 1e6, wall * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stride", type=int, default=1, help="use every N-th intel scan")
    args = parser.parse_args()
    params = SplitMergeParams()
    extract_lines(synthetic_room(360)[0], params)  # JIT / cache load, not timed
    if INTEL.exists():
        t0 = time.perf_counter()
        scans = [e.scan for e in iter_carmen(INTEL) if isinstance(e, ScanEvent)][::args.stride]
        parse = time.perf_counter() - t0
        us, wall = time_per_scan(scans, params)
        lines = [extract_lines(s, params) for s in scans]
        per_scan = np.array([len(l) for l in lines])
        per_line = np.concatenate([l.n_points for l in lines])
        print(f"intel.clf.gz: {len(scans)} scans x {len(scans[0])} beams (parsed in {parse:.1f} s)")
        print(f"  extraction: {us:7.1f} us/scan CPU, {wall:.1f} wall "
              f"(target <= 170 us; CPU ratio {us / 170:.2f})")
        print(f"  lines/scan: mean {per_scan.mean():.2f}, median {np.median(per_scan):.0f}, "
              f"min {per_scan.min()}, max {per_scan.max()}; total {per_scan.sum()} lines")
        print(f"  points/line: mean {per_line.mean():.1f}, median {np.median(per_line):.0f}, "
              f"min {per_line.min()}, max {per_line.max()}")
    else:
        print(f"intel log not found at {INTEL}: skipped")
    for n, target in ((360, 430.0), (1080, None)):
        scans = synthetic_room(n)
        us, wall = time_per_scan(scans, params)
        per_scan = np.mean([len(extract_lines(s, params)) for s in scans])
        extra = f"(target <= {target:.0f} us; CPU ratio {us / target:.2f})" if target else ""
        print(f"synthetic {n}-beam 360 deg room: {us:7.1f} us/scan CPU, {wall:.1f} wall "
              f"{extra}  lines/scan {per_scan:.2f}")


if __name__ == "__main__":
    main()
