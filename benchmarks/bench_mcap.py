"""Benchmark: what ``lfcs run --mcap`` costs on the Intel Research Lab log.

The whole command, as a user runs it -- reading the raw CARMEN log
(``../shared/data/logs/intel.clf.gz``, 13,631 scans; Haehnel, Freiburg SLAM
benchmark), localizing every scan, writing the trajectory CSV -- once
without and once with ``--mcap`` (the recording of :mod:`lfcs.io.recording.mcap_writer`),
alternately, ``--repeats`` times each after one warm-up of each (numba
kernels compiled and cached), in this process (``lfcs.cli.main._run``), against
a quick line map of the SLAM-corrected scans (``tests/log_slices.quick_map``,
as ``bench_pipeline.py``).  Measures CPU time (``time.process_time``; the
process pins itself to CPU 0, as ``taskset -c 0``; the wall time too) and prints the medians,
the extra time per scan and the ratio.  Target: the recording costs at most
30 % of the run's time.  Run: ``python benchmarks/bench_mcap.py [--repeats N]
[--scans N]``.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LOG = ROOT.parent / "shared" / "data" / "logs" / "intel.clf.gz"
CORRECTED = LOG.with_name("intel-corrected.clf.gz")
START = "-0.097248,-0.052526,0.047925"       # map pose of the first raw scan (data README)
TARGET = 0.30


def make_inputs(d: Path, scans: int):
    """The quick map, a start config and the log (its first ``scans`` scans when > 0)."""
    sys.path.insert(0, str(ROOT / "tests"))
    import gzip

    from log_slices import corrected_scans, quick_map

    from lfcs.io.maps.mapjson import write_map
    from lfcs.plugins.manager import load_registries

    regs = load_registries()
    write_map(quick_map(corrected_scans(CORRECTED, math.inf),
                        regs.extractors.create("split-and-merge")), d / "map.json")
    (d / "start.toml").write_text("[ekf]\ninitial_covariance = [0.0025, 0.0025, 0.0003]\n")
    if scans <= 0:
        return d / "map.json", d / "start.toml", LOG
    n = 0
    with gzip.open(LOG, "rt") as src, open(d / "log.clf", "w") as out:
        for line in src:
            n += line.startswith("FLASER")
            if n > scans:
                break
            out.write(line)
    return d / "map.json", d / "start.toml", d / "log.clf"


def run_once(args, walls=None) -> float:
    """CPU seconds of one ``lfcs run ARGS`` in this process (wall seconds appended to ``walls``)."""
    from lfcs.cli.main import _run

    w0, t0 = time.perf_counter(), time.process_time()
    code = _run(args)
    elapsed = time.process_time() - t0
    if walls is not None:
        walls.append(time.perf_counter() - w0)
    if code != 0:
        raise SystemExit(f"lfcs {' '.join(map(str, args))} failed ({code})")
    return elapsed


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scans", type=int, default=0, help="first N scans (default all)")
    args = parser.parse_args(argv)
    if not (LOG.exists() and CORRECTED.exists()):
        print(f"skipped: {LOG} not available", file=sys.stderr)
        return 0
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        map_path, config, log = make_inputs(d, args.scans)
        base = ["run", "--map", map_path, "--log", log, "--config", config,
                f"--initial-pose={START}", "--out", d / "t.csv", "-q"]
        plain, recorded = [*map(str, base)], [*map(str, base), "--mcap", str(d / "r.mcap")]
        run_once(plain), run_once(recorded)                      # warm-up (JIT, caches)
        times, walls = {"plain": [], "mcap": []}, {"plain": [], "mcap": []}
        for _ in range(args.repeats):
            times["plain"].append(run_once(plain, walls["plain"]))
            times["mcap"].append(run_once(recorded, walls["mcap"]))
        size = (d / "r.mcap").stat().st_size
        scans = sum(1 for line in open(d / "t.csv")) - 1
    t0, t1 = statistics.median(times["plain"]), statistics.median(times["mcap"])
    extra = (t1 - t0) / t0
    print(f"intel log: {scans} scans, CPU 0 only, {args.repeats} repeats (medians of CPU time)")
    print(f"  lfcs run          : {t0:6.2f} s  ({1e6 * t0 / scans:5.0f} us/scan)  "
          f"{' '.join(f'{v:.2f}' for v in times['plain'])}")
    print(f"  lfcs run --mcap   : {t1:6.2f} s  ({1e6 * t1 / scans:5.0f} us/scan)  "
          f"{' '.join(f'{v:.2f}' for v in times['mcap'])}")
    print(f"  recording costs   : {t1 - t0:6.2f} s  ({1e6 * (t1 - t0) / scans:5.0f} us/scan), "
          f"{100 * extra:.1f} % of the run (target <= {100 * TARGET:.0f} %: "
          f"{'met' if extra <= TARGET else 'NOT met'}); MCAP {size / 1e6:.1f} MB "
          f"({size / scans / 1e3:.1f} kB/scan)")
    w0, w1 = statistics.median(walls["plain"]), statistics.median(walls["mcap"])
    print(f"  wall time (median): {w0:.2f} s plain, {w1:.2f} s --mcap: "
          f"{100 * (w1 - w0) / w0:.1f} % (one thread: no work is moved off the clock)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
