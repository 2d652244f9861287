"""Conversion time per storey of the shared office IFC model (issue #9).

Target: a storey of ~250 walls at three heights (0.3, 1.0, 2.0 m) in <= 3 s on
one core, meshing by the geometry kernel included.  Run on one core:

    taskset -c 0 python benchmarks/bench_ifc.py

Times are CPU seconds (``time.process_time``: the shared machine's load moves
wall-clock time, much less CPU time); each storey is read ``REPEAT`` times and
the fastest is shown, with the wall-clock time of that run.
"""

from __future__ import annotations

import time
from pathlib import Path

from lfcs.io.plans.ifc.model import open_model
from lfcs.io.plans.ifc.reader import read_ifc_plan
from lfcs.mapping.convert import plan_to_linemap
from lfcs.mapping.plan import PlanReadOptions

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT.parent / "shared" / "data" / "ifc" / "Office_A_20110811.ifc"
REPEAT = 3


def main() -> None:
    if not MODEL.exists():
        print(f"skipped: {MODEL} absent")
        return
    model = open_model(MODEL)
    print(f"{'storey':<10} {'walls':>6} {'read+cut CPU s':>15} {'(wall s)':>9} "
          f"{'convert CPU s':>14} {'lines':>6}")
    for i, storey in enumerate(model.storeys):
        walls = sum(e.is_a("IfcWall") for e in model.elements(storey))
        runs = []
        for _ in range(REPEAT):
            w0, t0 = time.perf_counter(), time.process_time()
            plan = read_ifc_plan(MODEL, PlanReadOptions(storey=str(i), heights=[0.3, 1.0, 2.0]))
            runs.append((time.process_time() - t0, time.perf_counter() - w0))
        cpu, wall = min(runs)
        t1 = time.process_time()
        linemap, _ = plan_to_linemap(plan)
        t2 = time.process_time()
        print(f"{storey.name:<10} {walls:>6} {cpu:>15.2f} {wall:>9.2f} {t2 - t1:>14.2f} "
              f"{len(linemap):>6}")


if __name__ == "__main__":
    main()
