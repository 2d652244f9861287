"""Benchmark: DXF plan conversion against ezdxf's own read.

For each real plan in ../shared/data/dxf this prints the time of
``ezdxf.readfile`` alone, of the lfcs DXF reader (read + entity walk), of
the unit plausibility check, of ``lfcs.mapping.convert.plan_to_linemap`` (clean-up,
orientation, covariances) and of the whole conversion (reader + check +
plan_to_linemap), and the ratio whole / readfile.  Target: ratio <= 1.5.

Run: ``python benchmarks/bench_convert.py [--repeat N] [DXF ...]``.  Times are
the best of N runs (default 5), after one warm-up run, in seconds.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "dxf"
TARGET = 1.5


def best_of(repeat: int, fn) -> tuple[float, object]:
    """Best wall time of ``repeat`` calls of ``fn`` (after a warm-up) and its last result."""
    result = fn()
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - start)
    return best, result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plans", nargs="*", type=Path)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    plans = args.plans or sorted(DATA.glob("*.dxf"))
    if not plans:
        print(f"no plans: {DATA} is absent")
        return 0

    import ezdxf

    from lfcs.io.dxf_reader import read_dxf_plan
    from lfcs.mapping.plausibility import check_units

    try:
        from lfcs.mapping.convert import plan_to_linemap
    except ImportError:
        plan_to_linemap = None
        print("conversion module not yet available: timing the reader and the unit check only")

    header = (f"{'plan':<26} {'segments':>8} {'readfile':>9} {'reader':>8} {'units':>7} "
              f"{'to_map':>7} {'whole':>7} {'ratio':>6}")
    print(header)
    print("-" * len(header))
    worst = 0.0
    for path in plans:
        t_ezdxf, _ = best_of(args.repeat, lambda: ezdxf.readfile(path))
        t_read, plan = best_of(args.repeat, lambda: read_dxf_plan(path))
        t_units, _ = best_of(args.repeat, lambda: check_units(plan))
        t_map = 0.0
        if plan_to_linemap is not None:
            t_map, _ = best_of(args.repeat, lambda: plan_to_linemap(plan))

        def whole():
            read = read_dxf_plan(path)
            check_units(read)
            if plan_to_linemap is not None:
                plan_to_linemap(read)

        t_whole, _ = best_of(args.repeat, whole)
        ratio = t_whole / t_ezdxf
        worst = max(worst, ratio)
        print(f"{path.name:<26} {len(plan):>8} {t_ezdxf:>9.3f} {t_read:>8.3f} {t_units:>7.3f} "
              f"{t_map:>7.3f} {t_whole:>7.3f} {ratio:>6.2f}")
    scope = "whole conversion" if plan_to_linemap is not None else "reader + unit check"
    verdict = "meets" if worst <= TARGET else "MISSES"
    print(f"worst ratio ({scope} / ezdxf.readfile): {worst:.2f} -- {verdict} the "
          f"{TARGET}x target")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
