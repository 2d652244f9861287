"""Benchmark: DXF plan conversion against ezdxf's own read.

For each real plan in ../shared/data/dxf, with the layers that hold walls selected (what a
localization map needs, as ``docs/maps.md`` quotes) and with every layer, this prints the
CPU time of ``ezdxf.readfile`` alone, of the lfcs DXF reader (read + entity walk), of the
unit plausibility check, of ``lfcs.mapping.convert.plan_to_linemap`` (clean-up,
orientation, covariances) and of the whole conversion (reader + check + plan_to_linemap),
and the ratio whole / readfile.  Target: ratio <= 1.5.

Run: ``taskset -c 0 python benchmarks/bench_convert.py [--repeat N] [DXF ...]`` (plans given
on the command line are read with every layer).  Times are CPU seconds of this process
(``time.process_time``: other jobs on a shared machine do not count), the best of N runs
(default 5) after one warm-up run.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import ezdxf

from lfcs.io.plans.dxf_reader import read_dxf_plan
from lfcs.mapping.convert import plan_to_linemap
from lfcs.mapping.plan import PlanReadOptions
from lfcs.mapping.plausibility import check_units

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "dxf"
TARGET = 1.5
#: plan -> the layers that hold its walls (the `--layers` of docs/maps.md), None = all
CASES = [("ceco-house.dxf", ["wall*", "doorswindows"]), ("ceco-house.dxf", None),
         ("barcelona-pavilion.dxf", ["Walls", "Columns", "Crystal", "Doors"]),
         ("barcelona-pavilion.dxf", None), ("hal9k-hackerspace.dxf", None)]


def best_of(repeat: int, fn) -> tuple[float, object]:
    """Best CPU time (seconds) of ``repeat`` calls of ``fn`` (after a warm-up), last result."""
    result = fn()
    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        result = fn()
        best = min(best, time.process_time() - start)
    return best, result


def measure(path: Path, layers, repeat: int) -> tuple[int, list[float]]:
    """Segments read and the CPU times readfile, reader, units, to_map, whole (seconds)."""
    options = PlanReadOptions(layers=layers)
    t_ezdxf, _ = best_of(repeat, lambda: ezdxf.readfile(path))
    t_read, plan = best_of(repeat, lambda: read_dxf_plan(path, options))
    t_units, _ = best_of(repeat, lambda: check_units(plan))
    t_map, _ = best_of(repeat, lambda: plan_to_linemap(plan))

    def whole():
        read = read_dxf_plan(path, options)
        check_units(read)
        plan_to_linemap(read)

    t_whole, _ = best_of(repeat, whole)
    return len(plan), [t_ezdxf, t_read, t_units, t_map, t_whole]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plans", nargs="*", type=Path)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    cases = [(p, None) for p in args.plans] or [(DATA / n, layers) for n, layers in CASES
                                                if (DATA / n).exists()]
    if not cases:
        print(f"no plans: {DATA} is absent")
        return 0
    header = (f"{'plan':<24} {'layers':<28} {'segments':>8} {'readfile':>9} {'reader':>8} "
              f"{'units':>7} {'to_map':>7} {'whole':>7} {'ratio':>6}")
    print("CPU seconds, best of", args.repeat)
    print(header)
    print("-" * len(header))
    for path, layers in cases:
        n, (t_ezdxf, t_read, t_units, t_map, t_whole) = measure(path, layers, args.repeat)
        ratio = t_whole / t_ezdxf
        verdict = "meets" if ratio <= TARGET else "MISSES"
        label = ",".join(layers) if layers else "all"
        print(f"{path.name:<24} {label:<28} {n:>8} {t_ezdxf:>9.3f} {t_read:>8.3f} "
              f"{t_units:>7.3f} {t_map:>7.3f} {t_whole:>7.3f} {ratio:>6.2f} {verdict}")
    print(f"target: whole conversion / ezdxf.readfile <= {TARGET}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
