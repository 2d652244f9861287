"""Wall time of the paper-experiment sweep: here, on 2 local processes, on a 2-worker Dask
``LocalCluster``.

Run: ``python benchmarks/bench_sweep.py [--runs N] [--seconds S]`` (needs ``lfcs[dask]``).
Each case is one ``lfcs paper experiments`` command (a subprocess, start-up and numba
compilation included, as a user runs it): ``--jobs 1``, ``--jobs 2`` and
``--scheduler`` on a ``LocalCluster`` of 2 worker processes started beforehand (as a
cluster would already be running).  Prints the wall times and checks that the three
JSON reports are identical (the results do not depend on the executor).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _sweep(out: Path, runs: int, seconds: float, extra: list[str]) -> float:
    args = [sys.executable, "-m", "lfcs.cli.main", "paper", "experiments", "--runs", str(runs),
            "--seconds", str(seconds), "--fig8-seconds", str(seconds / 4), "--table1-scans",
            "10", "-q", "--json", str(out), *extra]
    t0 = time.perf_counter()
    subprocess.run(args, check=True, stdin=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=2)
    parser.add_argument("--seconds", type=float, default=20.0)
    opts = parser.parse_args()
    from distributed import LocalCluster

    with tempfile.TemporaryDirectory() as tmp, \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                         dashboard_address=None) as cluster:
        tmp = Path(tmp)
        cases = {"--jobs 1": [], "--jobs 2": ["--jobs", "2"],
                 "LocalCluster (2 worker processes)": ["--scheduler", cluster.scheduler_address]}
        times = {name: _sweep(tmp / f"{i}.json", opts.runs, opts.seconds, extra)
                 for i, (name, extra) in enumerate(cases.items())}
        texts = {(tmp / f"{i}.json").read_text() for i in range(len(cases))}
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    print(f"paper experiments sweep (--runs {opts.runs}, --seconds "
          f"{opts.seconds:g}); wall time ({os.cpu_count()} cores, load average {load})")
    for name, t in times.items():
        print(f"  {name:<36} {t:7.1f} s")
    print("  JSON identical across executors:", "yes" if len(texts) == 1 else "NO")


if __name__ == "__main__":
    main()
