"""Benchmark: CPU seconds of the bad inputs that once hung or ran for minutes.

The regression tests (``tests/test_bad_input_regressions.py``,
``tests/test_bad_bytes_regressions.py``, ``tests/test_fuzz.py``) check what each
case does (exit 2 and one line naming the file, or a capped result) with no time
limit but a hang guard; the speed they once bounded is printed here.  Each case
runs in this process (:func:`lfcs.testing.contract.run_inprocess`, as the tests do)
after a warm-up of the numba kernels, and the figure is its CPU time
(``time.process_time``: it holds on a busy machine).  Targets, the bounds the tests
held before: the YAML alias bomb, the 10^10-copy MINSERT, the audits of 2 and 10 km
rooms and a 1,000 km one, the 9 km line soup's export-grid (refused, and the grid of
its faces at 2 m) <= 30 s each; ``fit-motion`` on the bundled walk with a damaged and
with a wild truth <= 60 s; each case the long fuzz run found (``FOUND``,
``FOUND_BYTES``) <= 30 s; a case drawn by the fuzzer (``--fuzz N`` of them) <= 120 s.

Run: ``taskset -c 0 python benchmarks/bench_bad_input.py [--fuzz N]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from lfcs.io.maps.mapjson import write_map  # noqa: E402
from lfcs.simulation import simple as sm  # noqa: E402
from lfcs.testing.contract import run_inprocess  # noqa: E402
from lfcs.testing.fuzz import make_case, run_case  # noqa: E402
from lfcs.testing.fuzz_bytes import make_byte_case  # noqa: E402
from lfcs.testing.warmup import warm_kernels  # noqa: E402


def _cases(d: Path):
    """``(name, target s, lfcs arguments)`` of each case, its inputs written into ``d``."""
    from test_bad_bytes_regressions import WALK, WALK_TRUTH, damaged, wild_truth
    from test_bad_input_regressions import long_lines_map, minsert_plan, yaml_alias_bomb

    rooms = {}
    for size in (2_000, 10_000, 1e6):
        rooms[size] = d / f"room-{size:g}.json"
        write_map(sm.room_map(size, 0.8 * size, pillars=()), rooms[size])
    soup = long_lines_map(d / "long.json")
    bad = d / "damaged-truth.csv"
    damaged(WALK_TRUTH, bad, line=14, column=5, bad=b"\xff")
    return [
        ("validate: YAML alias bomb", 30, ["validate", yaml_alias_bomb(d / "bomb.yaml")]),
        ("convert: MINSERT of 10^10 copies", 30,
         ["convert", minsert_plan(d / "minsert.dxf"), "-o", d / "o.json"]),
        *[(f"audit: a {size:g} m room", 30, ["audit", path, "--json", d / "a.json"])
          for size, path in rooms.items()],
        ("export-grid: 9 km soup at 0.05 m (refused)", 30,
         ["export-grid", soup, "--height", "1", "--resolution", "0.05", "-o", d / "g.yaml"]),
        ("export-grid: 9 km soup, faces at 2 m", 30,
         ["export-grid", soup, "--height", "1", "--resolution", "2", "--outside", "free",
          "-o", d / "g2.yaml", "-q"]),
        ("fit-motion: walk, damaged truth", 60, ["fit-motion", WALK, "--poses", bad]),
        ("fit-motion: walk, a pose 1e6 m away", 60,
         ["fit-motion", WALK, "--poses", wild_truth(d / "wild-truth.csv")]),
    ]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fuzz", type=int, default=20, metavar="N",
                        help="fuzz cases drawn (seed 1), the slowest printed (default 20)")
    args = parser.parse_args(argv)
    from test_fuzz import FOUND, FOUND_BYTES

    seconds = warm_kernels()
    print(f"kernels: {'warm' if seconds is None else f'compiled in {seconds:.0f} s'}")
    print(f"{'case':48s} {'CPU s':>8s} {'target':>8s}  exit")
    over = 0

    def show(name, target, outcome):
        nonlocal over
        over += outcome.seconds > target
        flag = "" if outcome.seconds <= target else "  OVER"
        print(f"{name:48s} {outcome.seconds:8.2f} {'<= ' + str(target):>8s}  {outcome.code}{flag}",
              flush=True)

    with tempfile.TemporaryDirectory(prefix="lfcs-bench-bad-") as tmp:
        d = Path(tmp)
        for name, target, command in _cases(d):
            show(name, target, run_inprocess(*command))
        for seed, index in FOUND:
            show(f"fuzz found ({seed}, {index})", 30,
                 run_case(make_case(seed, index, d / "case"))[0])
        work = d / "bytes"
        work.mkdir()
        for seed, index in FOUND_BYTES:
            show(f"fuzz bytes found ({seed}, {index})", 30,
                 run_case(make_byte_case(seed, index, work))[0])
        drawn = [run_case(make_case(1, index, d / "case"))[0] for index in range(args.fuzz)]
        if drawn:
            slowest = max(drawn, key=lambda o: o.seconds)
            show(f"fuzz: slowest of {len(drawn)} drawn ({slowest.args[0]})", 120, slowest)
    print(f"{over} case(s) over target")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
