"""The issue's acceptance test on real data: a third-party-style ROS 2 player (a separate
process, its own IDL types, no lfcs: tests/ros2_bag_player.py) publishes a slice of the
Intel bag's /scan and /odom at 10x real time over Cyclone DDS (loopback only); the poses
``lfcs ros2 localize`` publishes on /lfcs/pose equal ``lfcs run`` on the same slice."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is in lfcs's ros2 and test extras")

from conftest import run_cli, shared_file  # noqa: E402
from log_slices import bag_slice, corrected_scans, quick_map  # noqa: E402
from ros2_support import HANG_GUARD, Probe, interrupt, lfcs_process, loopback_env  # noqa: E402
from ros2_support import wait_ready, wait_until  # noqa: E402
from test_cli_ros2 import _against, _poses  # noqa: E402

from lfcs.io.maps.mapjson import write_map  # noqa: E402
from lfcs.io.trajectories.trajectory import read_trajectory  # noqa: E402
from lfcs.plugins.manager import load_registries  # noqa: E402

N_SCANS = 250                      # about 50 s of the log
pytestmark = [pytest.mark.realdata, pytest.mark.slow]


@pytest.fixture(scope="module")
def intel(tmp_path_factory):
    d = tmp_path_factory.mktemp("intel_ros2")
    bag = shared_file("bags/intel.bag")
    scans = corrected_scans(shared_file("logs/intel-corrected.clf.gz"), math.inf)
    t0, pose0, _ = scans[0]              # the raw log's scan with these ranges: its pose
    t_end = bag_slice(bag, d / "slice.bag", t0, N_SCANS)
    near = [s for s in scans if s[0] < t_end + 30.0]
    write_map(quick_map(near, load_registries().extractors.create("split-and-merge")),
              d / "map.json")
    start = ",".join(f"{v:.9g}" for v in pose0)
    r = run_cli("run", "--map", d / "map.json", "--log", d / "slice.bag", "--initial-pose",
                start, "-o", d / "run.csv", "-q")
    assert r.code == 0, r
    return d, start, read_trajectory(d / "run.csv")


def test_a_third_party_player_at_10x_gives_lfcs_runs_poses(intel, monkeypatch):
    d, start, ref = intel
    env = loopback_env(monkeypatch)
    probe = Probe()
    # --max-lag 5: on the shared, loaded 2-core machine the node is sometimes not scheduled
    # for over 0.5 s (the default bound), and would drop those scans (benchmarks/bench_ros2.py
    # measures that); with 5 s it catches up instead, still bounded
    node = lfcs_process(env, "ros2", "localize", "--map", d / "map.json", "--initial-pose",
                        start, "--max-lag", "5")
    try:
        wait_ready(node)
        player = subprocess.run([sys.executable, os.path.join(os.path.dirname(__file__),
                                                              "ros2_bag_player.py"),
                                 str(d / "slice.bag"), "10"], env={**os.environ, **env},
                                capture_output=True, text=True, timeout=HANG_GUARD)
        assert player.returncode == 0, player.stderr
        last = round(float(ref["t"][-1]), 6)
        wait_until(lambda: last in _poses(probe.poses[-5:]), probe.poll, guard=30.0)
    finally:
        code, err = interrupt(node)
        probe.poll()
        probe.close()
    assert code == 0 and "Traceback" not in err, err
    dist, ang = _against(ref, _poses(probe.poses))
    n = len(ref["t"])
    assert len(dist) >= 0.98 * n, err
    assert np.median(dist) <= 0.01 and dist.max() <= 0.10, (np.median(dist), dist.max())
