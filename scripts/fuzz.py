#!/usr/bin/env python
"""Fuzz the bad-input contract of every lfcs command (issue #14).

    python scripts/fuzz.py --seed 1 --count 10000 [--workdir DIR] [--max-seconds 30] [--bytes]

Generates COUNT cases (lfcs.testing.fuzz.make_case: a valid input of one
format, mutated, given to a command that reads it, with hostile option values
and outputs sometimes aimed at an input), runs each in-process and checks the
contract: exit 0/1/2, one ``lfcs: error:`` line on exit 2, no traceback,
inputs byte-identical, no output left on failure, no NaN/inf in JSON/CSV
outputs, each case under MAX_SECONDS (after a warm-up that compiles the numba
kernels, not counted).  Prints the figures per format, per
command and per exit status, and every violation with the case that caused
it (seed, index, argv).  Exit status 1 when any violation was found.

``--bytes`` draws the cases of lfcs.testing.fuzz_bytes.make_byte_case
instead (issue 25): every text reader's input -- trajectory, truth and
relations files, CARMEN, JSON-lines and scan-text logs plain and gzipped,
maps, plans, configs, GeoJSON, the reports ``lfcs report`` reads, DXF --
damaged at the byte level (invalid UTF-8, NUL bytes, binary garbage, cuts,
damaged gzip streams) and given to each command that reads it.
"""

from __future__ import annotations

import argparse
import collections
import sys
import tempfile
import time
from pathlib import Path


def _warm_up(where: Path) -> float:
    """Run each compiled path once (numba compiles on first use), so the time bound of a case
    measures the case and not the compiler; returns the seconds it took."""
    from lfcs.testing.contract import room_log, room_map, run_inprocess

    where.mkdir(parents=True, exist_ok=True)
    m, log = room_map(where / "m.json"), room_log(where / "l.clf")
    t0 = time.perf_counter()
    for args in (["extract", log, "--json", where / "l.json", "-q"],
                 ["run", "--map", m, "--log", log, "--out", where / "t.csv", "-q"],
                 ["unevenness", log, "--json", where / "u.json", "-q"],
                 ["audit", m, "--json", where / "a.json", "-q"]):
        outcome = run_inprocess(*args)
        if outcome.code != 0:
            raise SystemExit(f"warm-up failed: {outcome}")
    return time.perf_counter() - t0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--count", type=int, default=1000)
    parser.add_argument("--start", type=int, default=0, help="first case index")
    parser.add_argument("--workdir", type=Path, default=None)
    parser.add_argument("--max-seconds", type=float, default=30.0)
    parser.add_argument("--bytes", action="store_true",
                        help="byte-level damage of every text reader (fuzz_bytes)")
    args = parser.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    from lfcs.testing.fuzz import make_case, run_case
    from lfcs.testing.fuzz_bytes import make_byte_case

    make = make_byte_case if args.bytes else make_case

    workdir = args.workdir or Path(tempfile.mkdtemp(prefix="lfcs-fuzz-")) / "case"
    t_warm = _warm_up(workdir.parent / "warm-up")
    print(f"warm-up (numba compilation, not counted): {t_warm:.0f} s", flush=True)
    by_fmt, by_cmd, by_code = (collections.Counter() for _ in range(3))
    by_mutation, bad_cmd = collections.Counter(), collections.Counter()
    violations, slowest = [], (0.0, None)
    t0 = time.perf_counter()
    for index in range(args.start, args.start + args.count):
        case = make(args.seed, index, workdir)
        outcome, problems = run_case(case, max_seconds=args.max_seconds)
        by_fmt[case.fmt] += 1
        by_cmd[case.args[0]] += 1
        by_code[outcome.code] += 1
        by_mutation[case.mutation] += 1
        slowest = max(slowest, (outcome.seconds, index))
        if problems:
            violations.append((index, case, outcome, problems))
            bad_cmd[case.args[0]] += 1
            print(f"VIOLATION seed={args.seed} index={index} {case.fmt}/{case.mutation}: "
                  f"{problems} argv={case.args} err={outcome.err[-400:]!r}", flush=True)
        if (index - args.start + 1) % 500 == 0:
            print(f"... {index - args.start + 1} cases, {len(violations)} violations, "
                  f"{time.perf_counter() - t0:.0f} s", flush=True)
    elapsed = time.perf_counter() - t0
    print(f"seed {args.seed}: {args.count} cases in {elapsed:.0f} s "
          f"({1e3 * elapsed / max(args.count, 1):.0f} ms/case), "
          f"{len(violations)} contract violations; slowest case {slowest[1]}: {slowest[0]:.2f} s")
    for title, counter in (("format", by_fmt), ("command", by_cmd), ("exit status", by_code),
                           ("mutation", by_mutation), ("command, violations", bad_cmd)):
        print(f"  by {title}: " + ", ".join(f"{k} {v}" for k, v in sorted(counter.items(),
                                                                         key=str)))
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
