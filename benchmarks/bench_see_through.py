"""Off the map or contradicted: coverage and beams through walls at true and moved poses.

For each log, the second half of the corrected log's scans against the *split* map (built
from its first half by ``bench_freiburg.py --part split``) and against the whole log's map
(``--part lying``, the defaults map): each scan at its corrected (true) sensor pose and at
that pose moved by N(0, 1 m) per axis and N(0, 0.3 rad) (seed 0).  Prints, for the scans
whose coverage is below the monitor's ``min_coverage``, the fraction of beams through
mapped walls (:func:`lfcs.localization.through_walls.see_through`): its median and 90th
percentile at the true poses, its 10th percentile and median at the moved ones, and the
share of moved poses the monitor would call off the map (``max_see_through``).  These are
the figures ``docs/localization.md`` ("Off the map") quotes.

Run: ``python benchmarks/bench_see_through.py --maps DIR`` where DIR holds
``{log}-split-map.json`` and ``{log}-defaults-map.json`` (``bench_freiburg.py --out DIR``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
LOGS = ROOT.parent / "shared" / "data" / "logs"


def _second_half(name: str):
    from lfcs.io.logs.carmen import iter_carmen
    from lfcs.scans.scan import ScanEvent

    scans = [e for e in iter_carmen(LOGS / f"{name}-corrected.clf.gz")
             if isinstance(e, ScanEvent)]
    return scans[len(scans) // 2::2]


def measure(linemap, scans, params, rng) -> dict:
    """Coverage and see-through at the true and at moved poses, for one map."""
    from lfcs.localization.scan_coverage import FaceField, map_fit
    from lfcs.localization.through_walls import see_through

    field, rows = FaceField.build(linemap), []
    for ev in scans:
        true = np.asarray(ev.odom_pose, float)
        moved = true + np.r_[rng.normal(0.0, 1.0, 2), rng.normal(0.0, 0.3)]
        rows.append([f(pose) for pose in (true, moved)
                     for f in (lambda p: map_fit(field, ev.scan, p).coverage,
                               lambda p: see_through(linemap, ev.scan, p).fraction)])
    r = np.array(rows)
    low_true, low_moved = r[:, 0] < params.min_coverage, r[:, 2] < params.min_coverage
    pct = lambda x, q: float(np.percentile(x, q)) if len(x) else None  # noqa: E731
    return {"scans": len(r), "low_true": float(low_true.mean()),
            "true_median": pct(r[low_true, 1], 50), "true_p90": pct(r[low_true, 1], 90),
            "moved_p10": pct(r[low_moved, 3], 10), "moved_median": pct(r[low_moved, 3], 50),
            "moved_off_map": 100 * float((r[low_moved, 3] <= params.max_see_through).mean())
            if low_moved.any() else None}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", type=Path, required=True, help="bench_freiburg.py --out DIR")
    ap.add_argument("--log", default="intel,aces")
    args = ap.parse_args(argv)
    if not LOGS.is_dir():
        print(f"skipped: {LOGS} is absent")
        return 0
    from lfcs.io.maps.mapjson import read_map
    from lfcs.localization.monitor import MonitorParams

    params = MonitorParams()
    print("| log | map | scans | coverage < min at true pose | through at true pose: median "
          "/ p90 | through at moved pose: p10 / median | moved poses off the map |")
    print("|---|---|---|---|---|---|---|")
    for name in args.log.split(","):
        scans = _second_half(name)
        for tag in ("split", "defaults"):
            path = args.maps / f"{name}-{tag}-map.json"
            if not path.exists():
                print(f"skipped {name} {tag}: {path} absent", file=sys.stderr)
                continue
            m = measure(read_map(path), scans, params, np.random.default_rng(0))
            f = {k: "—" if v is None else f"{v:.3f}" for k, v in m.items()}
            print(f"| {name} | {tag} | {m['scans']} | {100 * m['low_true']:.0f} % | "
                  f"{f['true_median']} / {f['true_p90']} | {f['moved_p10']} / "
                  f"{f['moved_median']} | {f['moved_off_map']} % |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
