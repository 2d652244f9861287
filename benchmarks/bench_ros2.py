"""Benchmark: ``lfcs ros2 localize`` live, end to end, over Cyclone DDS on loopback.

A slice of the Intel Research Lab bag (``../shared/data/bags/intel.bag``; Haehnel,
Freiburg SLAM benchmark) is played by ``lfcs ros2 play``'s engine
(:class:`lfcs.io.ros2.player.LogPlayer`, in this process) at 1x, 10x and as fast as
possible to one ``lfcs ros2 localize`` process (the log's restart between the runs
restarts its run: ``time_resets``), against a quick line map of the SLAM-corrected
scans (``tests/log_slices.quick_map``).  Measured per run: the latency from a scan
published (just before the write) to its pose received on ``/lfcs/pose`` (a DDS
listener in this process, the same clock): median, p99, max; the scans dropped by the
node (its ``/lfcs/status`` counters); the node's CPU time per scan (user + system of
the whole process, ``/proc``).  Target (issue 21): median <= 5 ms and p99 <= 20 ms at
10x on an idle 2-core machine; the load average is printed with the figures.
Loopback only (NetworkInterface lo, multicast off, peer 127.0.0.1), a random domain.
Run: ``python benchmarks/bench_ros2.py [--scans N] [--scans-1x N] [--json FILE]``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data"
sys.path.insert(0, str(ROOT / "tests"))

from ros2_support import LOOPBACK_URI  # noqa: E402


def make_inputs(d: Path, scans: int):
    """The bag slice, the quick map around it and the start pose."""
    from log_slices import bag_slice, corrected_scans, quick_map

    from lfcs.io.maps.mapjson import write_map
    from lfcs.plugins.manager import load_registries

    corrected = corrected_scans(SHARED / "logs" / "intel-corrected.clf.gz", math.inf)
    t0, pose0, _ = corrected[0]
    t_end = bag_slice(SHARED / "bags" / "intel.bag", d / "slice.bag", t0, scans)
    near = [s for s in corrected if s[0] < t_end + 30.0]
    write_map(quick_map(near, load_registries().extractors.create("split-and-merge")),
              d / "map.json")
    return d / "slice.bag", d / "map.json", ",".join(f"{v:.9g}" for v in pose0)


class Listener:
    """Receive times of ``/lfcs/pose`` by stamp, and the last ``/lfcs/status``."""

    def __init__(self, participant):
        from cyclonedds.core import Listener as DdsListener

        from lfcs.io.ros2 import convert, msgs

        self.received, self.status, self.lock = {}, {}, threading.Lock()
        outer = self

        class OnPose(DdsListener):
            def on_data_available(self, reader):
                now = time.perf_counter()
                for s in reader.take(N=100):
                    if isinstance(s, msgs.PoseWithCovarianceStamped):
                        with outer.lock:
                            outer.received[round(convert.from_time(s.header.stamp), 6)] = now

        class OnStatus(DdsListener):
            def on_data_available(self, reader):
                for s in reader.take(N=100):
                    if isinstance(s, msgs.String):
                        outer.status = json.loads(s.data)

        from cyclonedds.sub import DataReader

        from lfcs.io.ros2.dds import reader_qos

        p = participant
        self.readers = [DataReader(p.dp, p.topic("/lfcs/pose", msgs.PoseWithCovarianceStamped),
                                   qos=reader_qos(100), listener=OnPose()),
                        DataReader(p.dp, p.topic("/lfcs/status", msgs.String),
                                   qos=reader_qos(100), listener=OnStatus())]


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return math.nan


def one_run(player, events, rate, listener, pid, settle=3.0):
    """Play ``events`` at ``rate`` (0: as fast as possible); the figures of the run."""
    sent = {}
    with listener.lock:
        listener.received.clear()       # the stamps repeat from run to run (the same log)
    before = dict(listener.status)
    cpu0 = cpu_seconds(pid)
    player.play(events, rate, on_scan=lambda t, w: sent.__setitem__(round(t, 6), w))
    end = time.monotonic() + settle
    last = max(sent)
    while time.monotonic() < end and last not in listener.received:
        time.sleep(0.05)
    time.sleep(0.5)
    cpu = cpu_seconds(pid) - cpu0
    with listener.lock:
        lat = sorted((listener.received[t] - w) * 1e3 for t, w in sent.items()
                     if t in listener.received)
    after = listener.status
    dropped = sum(after.get(k, 0) - before.get(k, 0) for k in ("dropped_behind", "dropped_old"))
    p99 = lat[min(len(lat) - 1, int(math.ceil(0.99 * len(lat))) - 1)] if lat else math.nan
    return {"rate": rate or "max", "scans": len(sent), "poses": len(lat),
            "dropped_by_node": dropped, "lost_in_transit": len(sent) - len(lat) - dropped,
            "latency_ms": {"median": statistics.median(lat) if lat else math.nan, "p99": p99,
                           "max": lat[-1] if lat else math.nan},
            "cpu_ms_per_scan": 1e3 * cpu / max(len(lat), 1), "node_rss_mb": rss_mb(pid)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scans", type=int, default=1000, help="scans at 10x and max")
    ap.add_argument("--scans-1x", type=int, default=150, help="scans at 1x")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    if not (SHARED / "bags" / "intel.bag").exists():
        sys.exit("benchmark needs ../shared/data/bags/intel.bag")
    os.environ.update({"CYCLONEDDS_URI": LOOPBACK_URI,
                       "ROS_DOMAIN_ID": str(random.randint(1, 230))})
    from lfcs.io.logs.rosbag import read_bag
    from lfcs.io.ros2 import DEFAULT_NAMES
    from lfcs.io.ros2.dds import Participant
    from lfcs.io.ros2.player import LogPlayer

    with tempfile.TemporaryDirectory() as tmp:
        bag, map_path, start = make_inputs(Path(tmp), args.scans)
        events = list(read_bag(bag))
        node = subprocess.Popen([sys.executable, "-m", "lfcs.cli.main", "ros2", "localize",
                                 "--map", str(map_path), "--initial-pose", start],
                                stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
                                env={**os.environ, "PYTHONPATH": str(ROOT)})
        try:
            while "ready" not in (line := node.stderr.readline()):
                if not line:
                    sys.exit("the node ended before it was ready")
            participant = Participant()
            listener = Listener(participant)
            player = LogPlayer(participant, DEFAULT_NAMES)
            player.wait_for_subscribers(10.0)
            time.sleep(1.0)
            n1 = sum(1 for e in events if type(e).__name__ == "ScanEvent")
            first = [e for e in events if e.t <= _stamp_of_scan(events, min(args.scans_1x, n1))]
            load = os.getloadavg()
            runs = [one_run(player, first, 1.0, listener, node.pid),
                    one_run(player, events, 10.0, listener, node.pid),
                    one_run(player, events, 0.0, listener, node.pid)]
        finally:
            node.send_signal(2)
            err = node.communicate(timeout=120)[1]
    report = {"load_average_1_5_15": [round(v, 2) for v in load], "cpus": os.cpu_count(),
              "node_summary": err.strip().splitlines()[-1] if err.strip() else "", "runs": runs}
    for r in runs:
        lat = r["latency_ms"]
        print(f"rate {r['rate']!s:>4}: {r['scans']} scans, {r['poses']} poses, dropped by the "
              f"node {r['dropped_by_node']}, lost in transit {r['lost_in_transit']}; latency "
              f"median {lat['median']:.2f} ms, p99 {lat['p99']:.2f} ms, max {lat['max']:.2f} ms;"
              f" node CPU {r['cpu_ms_per_scan']:.2f} ms/scan, RSS {r['node_rss_mb']:.0f} MB")
    print(f"load average {report['load_average_1_5_15']} on {report['cpus']} CPUs")
    if args.json:
        args.json.write_text(json.dumps(report, indent=2) + "\n")


def _stamp_of_scan(events, k):
    """The stamp of the ``k``-th scan (1-based)."""
    n = 0
    for e in events:
        if type(e).__name__ == "ScanEvent":
            n += 1
            if n == k:
                return e.t
    return math.inf


if __name__ == "__main__":
    main()
