"""Benchmark: ``lfcs run`` on the real intel and aces logs, in-sample and by the
generalization protocol (issue 19).

Data: ``../shared/data/logs`` (Kümmerle et al., "On measuring the accuracy of SLAM
algorithms", Auton. Robots 27(4), 2009; Intel Research Lab data by D. Hähnel, ACES by
P. Beeson).  Every step is the command a user would run, in a scratch directory; every run
is scored by ``lfcs evaluate --relations`` on the tracked rows (the rows before a
``--global`` start is confirmed and the rows while lost are counted apart).

Parts (``--part``, comma separated; ``all`` = loo,split,lying,maps):

``insample``
    The former README table: ``fit-motion`` on the log's own corrected poses (with the
    scale and drift terms), aces' time offset -0.05 s chosen on aces, the map built from the
    same log's SLAM-corrected poses and refined on its raw scans, the run started at the
    pose of the first corrected scan.  Every number is chosen on the log it scores.
``loo``
    Leave-one-out: the motion noise fitted (``fit-motion --no-bias``) on the *other* log,
    no time offset (the other log's is not the robot's); map built and run (``--global``)
    with that config.
``split``
    The map from the first half of the corrected log's scans only (refined on the raw scans
    before the cut), the run (``--global``, defaults) on the whole raw log, scored on the
    relations whose two scans lie after the cut (``evaluate --start``): no scored scan
    helped build the map.
``lying``
    The defaults map (``build-map`` of the whole corrected log) and the raw log with its
    odometry made to lie (``lfcs.localization.motion.faults``): reversals read as forward,
    5 % scale, 2 deg/m heading drift, 0.5 m jumps every 200 scans, 10 % of the odometry
    dropped; and the clean log (``clean``: the reference, and the defaults' own row).

``maps``
    The same building mapped twice: ``build-map`` of the corrected log's even scans and of
    its odd scans (each refined on the whole raw log), and the lying suite's clean,
    reversals and jumps runs on each.  Two equally valid maps, a few faces apart: the spread
    of a figure between them is how much of it is the map's draw, not the localizer's.

``--config CFG`` adds a candidate configuration to every part but ``insample``: defaults
are chosen by comparing candidates on loo, split and lying, never on ``insample``.
Each row: scans, unconfirmed rows, lost % after confirmation, relation error of the tracked
rows (mean ± std, max), the every-row figure, relations scored / with an untracked end,
and the map's faces and coverage (when ``build-map`` writes it into the map's meta).
Run: ``nice python benchmarks/bench_freiburg.py [--part loo,split] [--log intel] [--out DIR
[--reuse]] [--config CFG] [--refine 2]``; the whole takes about an hour on the loaded
2-core machine (a build-map --refine 2 is 1-3 min of CPU per log, a run 10-40 s).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LOGS = ROOT.parent / "shared" / "data" / "logs"
#: corrected-log stamp + offset = raw-log stamp (data README)
OFFSETS = {"intel": 976052857.337, "aces": 70.180}
INITIAL_COV = {"ekf": {"initial_covariance": [0.0025, 0.0025, 0.0003]}}
#: laser-odometry time offsets chosen on each log (insample only): aces' odometry is 50 ms
#: early; intel's stamps are arrival times of bursts, so no offset applies there
TIME_OFFSETS = {"aces": -0.05}
OTHER = {"intel": "aces", "aces": "intel"}
PARTS = ("insample", "loo", "split", "lying", "maps")
MAP_VARIANTS = ("clean", "reversals", "jumps")
LYING = ("clean", "reversals", "scale", "drift", "jumps", "drop")


class Bench:
    """One benchmark session: the scratch directory, the candidate config, the options."""

    def __init__(self, out: Path, reuse: bool, refine: int, candidate: dict):
        self.out, self.reuse, self.refine, self.candidate = out, reuse, refine, candidate
        self.written = set()            # the lying logs this run wrote (made once)

    def lfcs(self, *args, output: Path | None = None) -> str:
        """Run ``lfcs ARGS`` (skipped with --reuse when ``output`` exists)."""
        if output is not None and self.reuse and output.exists():
            return ""
        proc = subprocess.run([sys.executable, "-m", "lfcs.cli.main", *map(str, args)],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            raise SystemExit(f"lfcs {' '.join(map(str, args))} failed:\n{proc.stderr}")
        return proc.stdout + proc.stderr

    def config(self, tag: str, *parts: dict) -> Path:
        """A JSON pipeline config: the candidate, then ``parts`` merged over it."""
        doc = {}
        for part in (self.candidate, *parts):
            _merge(doc, part)
        path = self.out / f"{tag}-config.json"
        path.write_text(json.dumps(doc, indent=1) + "\n")
        return path

    def build(self, tag, corrected, raw, cfg) -> Path:
        path = self.out / f"{tag}-map.json"
        self.lfcs("build-map", corrected, "--refine", self.refine, "--log", raw, "--config", cfg,
                  "-o", path, "-q", output=path)
        return path

    def score(self, tag, linemap, log, cfg, name, *run_args, eval_args=()) -> dict:
        """Run and evaluate; the evaluation JSON with the map's meta under ``"map"``."""
        csv, ev = self.out / f"{tag}.csv", self.out / f"{tag}-eval.json"
        self.lfcs("run", "--map", linemap, "--log", log, "--config", cfg, *run_args,
                  "--out", csv, "-q", output=csv)
        self.lfcs("evaluate", csv, "--relations", LOGS / f"{name}.relations", *eval_args,
                  "--json", ev, output=ev)
        doc = json.loads(ev.read_text())
        m = json.loads(Path(linemap).read_text())
        doc["map"] = {"faces": len(m["lines"]), **m.get("meta", {})}
        return doc


def _merge(into: dict, other: dict) -> None:
    for k, v in other.items():
        if isinstance(v, dict) and isinstance(into.get(k), dict):
            _merge(into[k], v)
        else:
            into[k] = v


def _toml(path: Path) -> dict:
    import tomllib

    return tomllib.loads(path.read_text())


def _paths(name):
    return LOGS / f"{name}.clf.gz", LOGS / f"{name}-corrected.clf.gz"


def initial_pose(name: str):
    """Map pose at the first raw scan: corrected pose (+) odometry^-1 of the identical scan."""
    from lfcs.io.logs.carmen import iter_carmen
    from lfcs.localization.mapbuild.logmap import odometry_to_map
    from lfcs.localization.mapbuild.posematch import ranges_key
    from lfcs.localization.se2 import compose
    from lfcs.scans.scan import ScanEvent

    raw, corr = _paths(name)
    first_corr = next(e for e in iter_carmen(corr) if isinstance(e, ScanEvent))
    key, first = ranges_key(first_corr.scan.ranges), None
    for ev in iter_carmen(raw):
        if isinstance(ev, ScanEvent):
            first = first or ev
            if ranges_key(ev.scan.ranges) == key:
                return compose(odometry_to_map(first_corr.odom_pose, ev.odom_pose),
                               first.odom_pose)
    raise SystemExit(f"{name}: no raw scan equals the first corrected scan")


def part_insample(b: Bench, name: str) -> list:
    raw, corr = _paths(name)
    fit = b.out / f"{name}-fit.toml"
    b.lfcs("fit-motion", raw, "--poses", corr, "--poses-offset", OFFSETS[name], "-o", fit,
           output=fit)
    extra = {"log": {"time_offset": TIME_OFFSETS[name]}} if name in TIME_OFFSETS else {}
    b_old, b.candidate = b.candidate, {}         # in-sample: the former table, as it was
    try:
        cfg = b.config(f"{name}-insample", _toml(fit), INITIAL_COV, extra)
    finally:
        b.candidate = b_old
    m = b.build(f"{name}-insample", corr, raw, cfg)
    pose0 = initial_pose(name)
    p0 = ",".join(f"{v:.6f}" for v in pose0)
    rows = [("insample", "fit on itself, offset, initial pose",
             b.score(f"{name}-insample", m, raw, cfg, name, f"--initial-pose={p0}"))]
    odo = b.out / f"{name}-odometry.csv"
    if not (b.reuse and odo.exists()):
        odometry_trajectory(name, pose0, odo)
    ev = b.out / f"{name}-odometry-eval.json"
    b.lfcs("evaluate", odo, "--relations", LOGS / f"{name}.relations", "--json", ev, output=ev)
    doc = json.loads(ev.read_text())
    doc["map"] = {"faces": 0}
    return rows + [("insample", "odometry alone", doc)]


def odometry_trajectory(name: str, pose0, path: Path) -> None:
    """The raw odometry of every scan, in the map frame, as a trajectory CSV."""
    import numpy as np

    from lfcs.io.logs.carmen import iter_carmen
    from lfcs.io.trajectories.trajectory import write_trajectory
    from lfcs.localization.records import Estimate
    from lfcs.localization.se2 import between, compose
    from lfcs.scans.scan import ScanEvent

    raw, _ = _paths(name)
    scans = [e for e in iter_carmen(raw) if isinstance(e, ScanEvent)]
    o0 = scans[0].odom_pose
    write_trajectory(path, [Estimate(ev.t, *map(float, compose(pose0, between(o0, ev.odom_pose))),
                                     np.eye(3), 0, 0, 0.0, False) for ev in scans])


def part_loo(b: Bench, name: str) -> list:
    raw, corr = _paths(name)
    other = OTHER[name]
    o_raw, o_corr = _paths(other)
    fit = b.out / f"{other}-nobias-fit.toml"
    b.lfcs("fit-motion", o_raw, "--poses", o_corr, "--poses-offset", OFFSETS[other],
           "--no-bias", "-o", fit, output=fit)
    cfg = b.config(f"{name}-loo", _toml(fit))
    m = b.build(f"{name}-loo", corr, raw, cfg)
    return [("loo", f"motion fitted on {other}",
             b.score(f"{name}-loo", m, raw, cfg, name, "--global"))]


def _halves(b: Bench, name: str):
    """The first halves (JSON-lines logs) of the corrected and raw logs, and the cut (raw s)."""
    from lfcs.io.logs.carmen import iter_carmen
    from lfcs.io.logs.jsonl_log import write_jsonl_log
    from lfcs.scans.scan import ScanEvent

    raw, corr = _paths(name)
    events = list(iter_carmen(corr))
    scans = [e.t for e in events if isinstance(e, ScanEvent)]
    cut = scans[len(scans) // 2]                     # corrected clock
    half_corr, half_raw = b.out / f"{name}-corrected-half.jsonl.gz", b.out / f"{name}-half.jsonl.gz"
    if not (b.reuse and half_corr.exists() and half_raw.exists()):
        write_jsonl_log(half_corr, (e for e in events if e.t < cut))
        write_jsonl_log(half_raw, (e for e in iter_carmen(raw) if e.t < cut + OFFSETS[name]))
    return half_corr, half_raw, cut + OFFSETS[name]


def part_split(b: Bench, name: str) -> list:
    raw, _ = _paths(name)
    half_corr, half_raw, cut = _halves(b, name)
    cfg = b.config(f"{name}-split")
    m = b.build(f"{name}-split", half_corr, half_raw, cfg)
    return [("split", "map from the first half, scored on the second",
             b.score(f"{name}-split", m, raw, cfg, name, "--global",
                     eval_args=("--start", repr(cut))))]


def lying_functions():
    """``variant(events, name, seed) -> events``: the library's lying-odometry suite."""
    try:
        from lfcs.localization.motion.faults import lying_variant
    except ImportError as exc:
        raise SystemExit(f"--part lying needs lfcs.localization.motion.faults ({exc})") from None
    return lying_variant


def _variant_logs(b: Bench, name: str, variants):
    """``(variant, log)`` of the raw log made to lie (``clean``: the raw log itself), written
    as JSON lines once per ``--out`` (kept with ``--reuse``, or when this run wrote it)."""
    from lfcs.io.logs.carmen import iter_carmen
    from lfcs.io.logs.jsonl_log import write_jsonl_log

    raw, _ = _paths(name)
    events = None
    for v in variants:
        log = raw if v == "clean" else b.out / f"{name}-{v}.jsonl.gz"
        if log != raw and not ((b.reuse or log in b.written) and log.exists()):
            events = events if events is not None else list(iter_carmen(raw))
            write_jsonl_log(log, lying_functions()(events, v, 0))
            b.written.add(log)
        yield v, log


def part_lying(b: Bench, name: str, variants=LYING) -> list:
    raw, corr = _paths(name)
    cfg = b.config(f"{name}-defaults")
    m = b.build(f"{name}-defaults", corr, raw, cfg)
    return [("lying", v, b.score(f"{name}-{v}", m, log, cfg, name, "--global"))
            for v, log in _variant_logs(b, name, variants)]


def _every_other(b: Bench, name: str, parity: int) -> Path:
    """The corrected log with every other scan (``parity`` 0: the even ones), JSON lines."""
    from lfcs.io.logs.carmen import iter_carmen
    from lfcs.io.logs.jsonl_log import write_jsonl_log
    from lfcs.scans.scan import ScanEvent

    def kept(events):
        scans = 0
        for ev in events:
            if isinstance(ev, ScanEvent):
                scans += 1
                if (scans - 1) % 2 != parity:
                    continue
            yield ev

    _, corr = _paths(name)
    path = b.out / f"{name}-corrected-{('even', 'odd')[parity]}.jsonl.gz"
    if not (b.reuse and path.exists()):
        write_jsonl_log(path, kept(iter_carmen(corr)))
    return path


def part_maps(b: Bench, name: str, variants=MAP_VARIANTS) -> list:
    raw, _ = _paths(name)
    cfg = b.config(f"{name}-defaults")
    rows = []
    for parity, label in enumerate(("even", "odd")):
        m = b.build(f"{name}-{label}", _every_other(b, name, parity), raw, cfg)
        rows += [("maps", f"{label} scans' map: {v}",
                  b.score(f"{name}-{label}-{v}", m, log, cfg, name, "--global"))
                 for v, log in _variant_logs(b, name, variants)]
    return rows


def _f(x, digits=4):
    return "—" if x is None else f"{x:.{digits}f}"


def _coverage(meta: dict) -> str:
    """``points / scan median`` of the map's coverage of its log (build-map's meta)."""
    c = meta.get("coverage")
    if not isinstance(c, dict) or not {"points", "scan_median"} <= set(c):
        return "—"
    return f"{100 * c['points']:.0f} % / {100 * c['scan_median']:.0f} %"


HEADER = ("| log | part | variant | scans | unconfirmed | lost after confirmation | relation "
          "error, tracked rows (m) | max (m) | every row (m) | relations scored / end not "
          "tracked | map faces | coverage: points / scan median |\n|---|---|---|---|---|---|---|---|---|---|---|---|")


def table_row(name: str, part: str, variant: str, ev: dict) -> str:
    """One markdown row of an evaluation JSON (version 3; older ones lack the split)."""
    r, a = ev["relations"], ev.get("relations_all_rows") or ev["relations"]
    unconf = ev.get("unconfirmed", 0) or 0
    after = ev["scans"] - unconf
    lost = 100 * ev["lost"] / after if after else 0.0
    err = f"{_f(r['trans_mean'])} ± {_f(r['trans_std'])}"
    return (f"| {name} | {part} | {variant} | {ev['scans']} | {unconf} | {lost:.1f} % | {err} | "
            f"{_f(r['trans_max'], 3)} | {_f(a['trans_mean'])} | {r['used']} / "
            f"{r.get('untracked', 0)} | {ev['map']['faces']} | {_coverage(ev['map'])} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", default="all", help=f"comma separated: {', '.join(PARTS)}, all")
    ap.add_argument("--log", default="intel,aces", help="comma separated: intel, aces")
    ap.add_argument("--refine", type=int, default=2, help="build-map --refine N")
    ap.add_argument("--config", type=Path, default=None,
                    help="candidate defaults (TOML) added to every part but insample")
    ap.add_argument("--out", type=Path, default=None, help="keep the outputs here")
    ap.add_argument("--reuse", action="store_true",
                    help="skip the steps whose outputs are in --out already")
    args = ap.parse_args(argv)
    parts = PARTS[1:] if args.part == "all" else tuple(args.part.split(","))
    if unknown := set(parts) - set(PARTS) or set(args.log.split(",")) - set(OFFSETS):
        ap.error(f"unknown part or log: {', '.join(sorted(unknown))}")
    if not LOGS.is_dir():
        print(f"skipped: {LOGS} is absent")
        return 0
    out = args.out or Path(tempfile.mkdtemp(prefix="lfcs-freiburg-"))
    out.mkdir(parents=True, exist_ok=True)
    b = Bench(out, args.reuse, args.refine, {} if args.config is None else _toml(args.config))
    print(HEADER, flush=True)
    for name in args.log.split(","):
        for part in parts:
            t0 = time.perf_counter()
            for p, variant, ev in globals()[f"part_{part}"](b, name):
                print(table_row(name, p, variant, ev), flush=True)
            print(f"<!-- {name} {part}: {time.perf_counter() - t0:.0f} s -->", flush=True)
    print(f"outputs in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
