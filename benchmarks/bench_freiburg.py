"""Benchmark: the Freiburg relation metric of ``lfcs run`` on the real intel and aces logs.

For each log (``../shared/data/logs``; Kümmerle et al., "On measuring the accuracy of SLAM
algorithms", Auton. Robots 27(4), 2009; Intel Research Lab data by D. Hähnel, ACES by
P. Beeson) it runs the commands a user would, in a scratch directory:

1. ``lfcs fit-motion RAW --poses CORRECTED --poses-offset S -o fit.toml`` (ML odometry noise,
   NEES before/after), and a run config = that snippet + ``[ekf] initial_covariance`` (+ the
   log's ``[log] time_offset``, aces -0.05 s; ``--default`` uses the default motion model,
   ``--no-offset`` no offset);
2. ``lfcs build-map CORRECTED --refine N --log RAW --config run.toml -o map.json``;
3. ``lfcs run --map map.json --log RAW --config run.toml --initial-pose P --out traj.csv``;
4. ``lfcs evaluate traj.csv --relations RELATIONS --json eval.json``;

and scores odometry alone (the raw log's odometry put in the map frame) the same way.
Prints one table row per log.  Takes about 5 minutes per log on one loaded core.
Run: ``python benchmarks/bench_freiburg.py [--logs intel,aces] [--refine 2] [--out DIR]``.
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
INITIAL_COV = "[ekf]\ninitial_covariance = [0.0025, 0.0025, 0.0003]\n"
#: laser-odometry time offsets, s (aces: odometry 50 ms earlier; intel's stamps are arrival
#: times of bursts -- 4 odometry messages and 2 scans within 1.4 ms -- so no offset applies)
TIME_OFFSETS = {"aces": -0.05}


def lfcs(*args) -> str:
    proc = subprocess.run([sys.executable, "-m", "lfcs.cli.main", *map(str, args)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"lfcs {' '.join(map(str, args))} failed:\n{proc.stderr}")
    return proc.stdout + proc.stderr


def initial_pose(name: str):
    """Map pose at the first raw scan: corrected pose (+) odometry^-1 of the identical scan."""
    from lfcs.io.logs.carmen import iter_carmen
    from lfcs.localization.mapbuild.logmap import odometry_to_map
    from lfcs.localization.mapbuild.posematch import ranges_key
    from lfcs.localization.se2 import compose
    from lfcs.scans.scan import ScanEvent

    corr = next(e for e in iter_carmen(LOGS / f"{name}-corrected.clf.gz")
                if isinstance(e, ScanEvent))
    key, first = ranges_key(corr.scan.ranges), None
    for ev in iter_carmen(LOGS / f"{name}.clf.gz"):
        if isinstance(ev, ScanEvent):
            first = first or ev
            if ranges_key(ev.scan.ranges) == key:
                return compose(odometry_to_map(corr.odom_pose, ev.odom_pose), first.odom_pose)
    raise SystemExit(f"{name}: no raw scan equals the first corrected scan")


def odometry_trajectory(name: str, pose0, path: Path) -> None:
    """The raw odometry of every scan, in the map frame, as a trajectory CSV."""
    import numpy as np

    from lfcs.io.logs.carmen import iter_carmen
    from lfcs.io.trajectories.trajectory import write_trajectory
    from lfcs.localization.se2 import between, compose
    from lfcs.localization.pipeline import Estimate
    from lfcs.scans.scan import ScanEvent

    scans = [e for e in iter_carmen(LOGS / f"{name}.clf.gz") if isinstance(e, ScanEvent)]
    o0 = scans[0].odom_pose
    recs = []
    for ev in scans:
        p = compose(pose0, between(o0, ev.odom_pose))
        recs.append(Estimate(ev.t, *map(float, p), np.eye(3), 0, 0, 0.0, False))
    write_trajectory(path, recs)


def one_log(name: str, d: Path, refine: int, default: bool, offset: bool) -> dict:
    raw, corr = LOGS / f"{name}.clf.gz", LOGS / f"{name}-corrected.clf.gz"
    rel = LOGS / f"{name}.relations"
    pose0 = initial_pose(name)
    p0 = ",".join(f"{v:.6f}" for v in pose0)
    t0 = time.perf_counter()
    fit = lfcs("fit-motion", raw, "--poses", corr, "--poses-offset", OFFSETS[name],
               "-o", d / f"{name}-fit.toml")
    nees = next(l for l in fit.splitlines() if l.startswith("mean NEES"))
    run_cfg = d / f"{name}-run.toml"
    text = INITIAL_COV if default else (d / f"{name}-fit.toml").read_text() + "\n" + INITIAL_COV
    if offset and name in TIME_OFFSETS:
        text += f"\n[log]\ntime_offset = {TIME_OFFSETS[name]!r}\n"
    run_cfg.write_text(text)
    lfcs("build-map", corr, "--refine", refine, "--log", raw, "--config", run_cfg,
         "-o", d / f"{name}-map.json", "--png", d / f"{name}-map.png", "-q")
    lfcs("run", "--map", d / f"{name}-map.json", "--log", raw, "--config", run_cfg,
         f"--initial-pose={p0}", "--out", d / f"{name}.csv", "-q")
    lfcs("evaluate", d / f"{name}.csv", "--relations", rel, "--json", d / f"{name}-eval.json",
         "--png", d / f"{name}-eval.png")
    odometry_trajectory(name, pose0, d / f"{name}-odom.csv")
    lfcs("evaluate", d / f"{name}-odom.csv", "--relations", rel,
         "--json", d / f"{name}-odom-eval.json")
    ev = json.loads((d / f"{name}-eval.json").read_text())
    od = json.loads((d / f"{name}-odom-eval.json").read_text())
    return {"log": name, "nees": nees, "seconds": time.perf_counter() - t0, "eval": ev,
            "odom": od}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--logs", default="intel,aces")
    ap.add_argument("--refine", type=int, default=2)
    ap.add_argument("--default", action="store_true",
                    help="run with the default motion model, not the fitted one")
    ap.add_argument("--no-offset", action="store_true", help="no laser-odometry time offset")
    ap.add_argument("--out", type=Path, default=None, help="keep the outputs here")
    args = ap.parse_args(argv)
    if not LOGS.is_dir():
        print(f"skipped: {LOGS} is absent")
        return 0
    out = args.out or Path(tempfile.mkdtemp(prefix="lfcs-freiburg-"))
    out.mkdir(parents=True, exist_ok=True)
    print("| log | scans | lost | relation trans. mean ± std (m) | max (m) | rot. mean (deg) "
          "| odometry alone (m) | time (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.logs.split(","):
        r = one_log(name, out, args.refine, args.default, not args.no_offset)
        e, o = r["eval"], r["odom"]["relations"]
        rel = e["relations"]
        print(f"| {name} | {e['scans']} | {e['lost']} | {rel['trans_mean']:.4f} ± "
              f"{rel['trans_std']:.4f} | {rel['trans_max']:.3f} | {rel['rot_mean_deg']:.3f} | "
              f"{o['trans_mean']:.3f} | {r['seconds']:.0f} |", flush=True)
        print(f"<!-- {name}: {r['nees']} -->", flush=True)
    print(f"outputs in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
