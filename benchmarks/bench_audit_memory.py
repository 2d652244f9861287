"""Benchmark of ``lfcs audit``'s peak memory (issue 24): peak resident set and CPU seconds.

Writes the generated 168 x 93 m floor (:func:`lfcs.simulation.floors.multiwing_floor`)
as an ``lfcs-map`` and runs ``lfcs audit MAP --resolution R --json R.json -q`` in a
child process per case (as ``/usr/bin/time -v`` measures it: the child's own
``ru_maxrss`` and user + system CPU, from ``os.wait4``), beside the estimate that
refuses an audit above ``LFCS_MAX_AUDIT_MEMORY``
(:func:`lfcs.audit.area_coverage.audit_memory_mb`).  The cases of ``docs/audit.md``
("Large plans", "Memory"): 0.5 m and 0.15 m at one heading, 0.25 m at
``--fov-deg 270 --headings 8``; ``--resolution 0.09`` (1.65 million cells,
minutes) with ``--large``.  Then the per-cell cost between the two one-heading cases.

Run: ``python benchmarks/bench_audit_memory.py [--large]`` (MB = 1,000 KB, as the docs);
the children audit with the lfcs this script imports (``PYTHONPATH=. python ...`` for
a working tree).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import lfcs
from lfcs.audit.area_coverage import audit_memory_mb
from lfcs.io.maps.mapjson import write_map
from lfcs.simulation.floors import multiwing_floor

CASES = [("0.5", ()), ("0.15", ()), ("0.25", ("--fov-deg", "270", "--headings", "8"))]
LARGE = [("0.09", ())]


def run_case(map_path: Path, out: Path, resolution: str, extra) -> dict:
    """One ``lfcs audit`` in a child process: its cells, peak memory (MB) and CPU (s)."""
    argv = [sys.executable, "-m", "lfcs.cli.main", "audit", str(map_path), "--resolution",
            resolution, *extra, "--json", str(out), "-q"]
    tree = str(Path(lfcs.__file__).resolve().parents[1])  # the children run this lfcs
    env = {**os.environ, "LFCS_MAX_AUDIT_MEMORY": "100000",  # measure, do not refuse
           "PYTHONPATH": os.pathsep.join(filter(None, [tree, os.environ.get("PYTHONPATH")]))}
    proc = subprocess.Popen(argv, env=env)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode:
        raise SystemExit(f"lfcs audit exited {proc.returncode}: {' '.join(argv)}")
    report = json.loads(out.read_text())
    headings = report["sensor"].get("headings") or 1
    return {"cells": report["summary"]["cells"], "headings": headings,
            "peak_mb": usage.ru_maxrss / 1000.0, "cpu_s": usage.ru_utime + usage.ru_stime}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--large", action="store_true", help="also 0.09 m (1.65 M cells)")
    args = parser.parse_args()
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        map_path = Path(tmp) / "large.json"
        write_map(multiwing_floor(), map_path)
        for resolution, extra in CASES + (LARGE if args.large else []):
            r = run_case(map_path, Path(tmp) / "r.json", resolution, extra)
            rows[(resolution, extra)] = r
            print(f"--resolution {resolution} {' '.join(extra)}: {r['cells']:,} cells, "
                  f"{r['headings']} heading(s): peak {r['peak_mb']:,.0f} MB, "
                  f"{r['cpu_s']:.1f} s cpu; estimate "
                  f"{audit_memory_mb(r['cells'], r['headings']):,.0f} MB", flush=True)
    a, b = rows[CASES[0]], rows[CASES[1]]
    per_cell = (b["peak_mb"] - a["peak_mb"]) / (b["cells"] - a["cells"]) * 1000.0
    print(f"per cell at one heading: {per_cell:.2f} KB over "
          f"{a['peak_mb'] - a['cells'] * per_cell / 1000.0:.0f} MB")


if __name__ == "__main__":
    main()
