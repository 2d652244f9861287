"""The soak of issue #12: a 5-hour run (72,000 scans at 4 Hz) simulated and localized
as a stream in the 40 x 40 m paper room with 30 people, laser at 2.0 m.

Run: ``python benchmarks/soak.py [--scans 72000] [--seed 0]``.  Prints the scans
localized, the lost ones (no estimate, or the lost-track monitor's flag), the mean
NEES of the pose with its 95 % band (:func:`lfcs.localization.motion.fit.nees_band`,
the band of a mean of independent chi-square(3) terms), the process's resident
memory (RSS) after the first 1,000 scans and at the end, and the wall and CPU time.
The simulator (:func:`lfcs.simulation.stream.stream_tour`) holds one chunk of
poses at a time and the localizer is a generator, so memory stays flat.
"""

from __future__ import annotations

import argparse
import resource
import time
from pathlib import Path

import numpy as np


def rss_mb() -> float:
    """Resident set size of this process, MB (Linux ``/proc``; peak RSS elsewhere)."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
        return pages * resource.getpagesize() / 2**20
    except OSError:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def soak(scans: int = 72000, seed: int = 0, *, people: int = 30, height: float = 2.0,
         size: float = 40.0, report_every: int = 0) -> dict:
    """Simulate and localize ``scans`` scans; returns the figures (see the module docstring)."""
    import lfcs
    from lfcs.geometry import angle_diff
    from lfcs.localization.motion.fit import nees_band
    from lfcs.simulation.people import Crowd
    from lfcs.simulation.robot import LaserSpec, OdometrySpec
    from lfcs.simulation.paper_rooms import paper_room
    from lfcs.simulation.stream import stream_tour
    from lfcs.simulation.world import make_world

    room_rng, crowd_rng, robot_rng = (np.random.default_rng(s)
                                      for s in np.random.SeedSequence(seed).spawn(3))
    linemap = paper_room(size, room_rng)
    world = make_world(linemap)
    crowd = Crowd(world, people, crowd_rng) if people else None
    laser, odometry = LaserSpec(height=height), OdometrySpec()
    truth = {}

    def events():
        for event, row in stream_tour(world, crowd, laser=laser, odometry=odometry,
                                      rng=robot_rng, seconds=(scans - 1) / laser.rate):
            if row is not None:
                truth[row[0]] = row[1:]
            yield event

    t0, c0 = time.perf_counter(), time.process_time()
    n = lost = 0
    nees_sum, rss = 0.0, {}
    for est in lfcs.localize(linemap.at_height(height), events()):
        x, y, th = truth.pop(est.t)
        e = np.array([est.x - x, est.y - y, float(angle_diff(est.theta, th))])
        nees_sum += float(e @ np.linalg.solve(est.cov, e))
        n += 1
        lost += bool(est.lost)
        if n == 1000:
            rss["after_1000"] = rss_mb()
        if report_every and n % report_every == 0:
            print(f"  {n} scans, mean NEES {nees_sum / n:.3f}, RSS {rss_mb():.1f} MB", flush=True)
    lo, hi = nees_band(n)
    return {"scans": n, "expected": scans, "lost": lost + (scans - n),
            "mean_nees": nees_sum / n, "band": (lo, hi),
            "rss_after_1000_mb": rss.get("after_1000", float("nan")), "rss_end_mb": rss_mb(),
            "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
            "people_entered": (crowd.next_id - people) if crowd else 0,
            "pending_truth": len(truth)}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scans", type=int, default=72000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--people", type=int, default=30)
    ap.add_argument("--report-every", type=int, default=10000)
    args = ap.parse_args(argv)
    r = soak(args.scans, args.seed, people=args.people, report_every=args.report_every)
    lo, hi = r["band"]
    inside = "inside" if lo <= r["mean_nees"] <= hi else "OUTSIDE"
    print(f"soak: {r['scans']} of {r['expected']} scans localized, {r['lost']} lost; "
          f"{r['people_entered']} people entered and left")
    print(f"mean NEES {r['mean_nees']:.3f}, 95 % band [{lo:.3f}, {hi:.3f}]: {inside}")
    print(f"RSS after 1,000 scans {r['rss_after_1000_mb']:.1f} MB, at the end "
          f"{r['rss_end_mb']:.1f} MB")
    print(f"wall {r['wall_s']:.1f} s, CPU {r['cpu_s']:.1f} s")
    return r


if __name__ == "__main__":
    main()
