"""``lfcs ros2 localize`` / ``lfcs ros2 play`` through the CLI, over real Cyclone DDS between
real processes, loopback only (tests/ros2_support.py): the poses on /lfcs/pose are those of
``lfcs run`` on the same log, SIGINT ends cleanly with --output / --mcap complete, a restarted
publisher is picked up again, /initialpose re-initialises, /map reaches a late joiner."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is in lfcs's ros2 and test extras")

from conftest import ROOT, assert_user_error, run_cli, shared_file  # noqa: E402
from ros2_support import (HANG_GUARD, Probe, interrupt, lfcs_process, loopback_env,  # noqa: E402
                          wait_ready, wait_until, websocket_text_frames)

from lfcs.io.ros2.convert import from_time, yaw_of  # noqa: E402
from lfcs.io.trajectories.trajectory import read_trajectory  # noqa: E402

WALK = ROOT / "maps" / "office-walk.jsonl.gz"
pytestmark = pytest.mark.slow


def test_without_the_extra_lfcs_ros2_exits_2_with_the_pip_command(tmp_path):
    fake = tmp_path / "cyclonedds"
    fake.mkdir()
    (fake / "__init__.py").write_text("raise ImportError('not installed')\n")
    env = {"PYTHONPATH": os.pathsep.join([str(tmp_path), str(ROOT)])}
    for args in (["play", WALK], ["localize", "--map", tmp_path / "m.json"]):
        res = run_cli("ros2", *args, env=env)
        assert_user_error(res, "pip install 'lfcs[ros2]'")


def test_bad_names_and_domain_are_one_line_errors(tmp_path):
    res = run_cli("ros2", "play", WALK, "--remap", "/scan:=not a topic")
    assert_user_error(res, "ROS 2 topic name")
    res = run_cli("ros2", "play", WALK, "--remap", "/nope:=/x")
    assert_user_error(res, "--remap")
    res = run_cli("ros2", "play", WALK, env={"ROS_DOMAIN_ID": "999"})
    assert_user_error(res, "ROS_DOMAIN_ID")
    res = run_cli("ros2", "play", WALK, env={"CYCLONEDDS_URI": "<CycloneDDS><Bogus/></CycloneDDS>",
                                            "ROS_DOMAIN_ID": "7"})
    assert_user_error(res, "CYCLONEDDS_URI", "Bogus: unknown element")   # Cyclone's own words
    res = run_cli("ros2", "play", tmp_path / "missing.jsonl")
    assert_user_error(res, "missing.jsonl")
    res = run_cli("ros2", "localize", "--map", tmp_path / "missing.json")
    assert_user_error(res, "missing.json")


@pytest.fixture(scope="module")
def office(tmp_path_factory):
    """The office map and ``lfcs run`` on the first 12 s of the walk (about 60 scans)."""
    d = tmp_path_factory.mktemp("office")
    r = run_cli("convert", ROOT / "maps/office.dxf", "--layer-config",
                ROOT / "maps/office-layers.toml", "-o", d / "map.json")
    assert r.code == 0, r
    log = d / "walk.jsonl"
    import gzip

    with gzip.open(WALK, "rt") as fh:       # the first 12 s
        log.write_text("".join(l for l in fh if json.loads(l)["t"] < 12.0))
    r = run_cli("run", "--map", d / "map.json", "--log", log, "--height", "2.0", "--config",
                ROOT / "maps/pipeline.toml", "-o", d / "run.csv", "-q")
    assert r.code == 0, r
    return d, log, read_trajectory(d / "run.csv")


def _poses(messages):
    """``{stamp: (x, y, theta)}`` of PoseWithCovarianceStamped messages."""
    return {round(from_time(m.header.stamp), 6): (m.pose.pose.position.x, m.pose.pose.position.y,
                                                   yaw_of(m.pose.pose.orientation))
            for m in messages}


def _against(reference, poses):
    """Position and heading differences of the reference rows found in ``poses``."""
    d, a = [], []
    for t, x, y, th in zip(reference["t"], reference["x"], reference["y"], reference["theta"]):
        p = poses.get(round(float(t), 6))
        if p is not None:
            d.append(math.hypot(p[0] - x, p[1] - y))
            a.append(abs(math.remainder(p[2] - th, math.tau)))
    return np.array(d), np.array(a)


def _node(env, d, *extra):
    node = lfcs_process(env, "ros2", "localize", "--map", d / "map.json", "--height", "2.0",
                        "--config", ROOT / "maps/pipeline.toml", "--max-lag", "30", *extra)
    wait_ready(node)
    return node


def _play(env, log, *extra):
    res = subprocess.run([sys.executable, "-m", "lfcs.cli.main", "ros2", "play", str(log),
                          *map(str, extra)], env={**os.environ, **env}, capture_output=True,
                         text=True, timeout=HANG_GUARD, stdin=subprocess.DEVNULL)
    assert res.returncode == 0, res.stderr
    return res


def test_play_drives_localize_to_lfcs_runs_poses_and_sigint_completes_outputs(
        office, tmp_path, monkeypatch):
    d, log, ref = office
    env = loopback_env(monkeypatch)
    probe = Probe()
    node = _node(env, d, "-o", tmp_path / "live.csv", "--mcap", tmp_path / "live.mcap")
    try:
        assert wait_until(lambda: probe.maps, probe.poll)        # /map: latched, late joiner
        _play(env, log, "--rate", "4")
        n = len(ref["t"])
        assert wait_until(lambda: len(probe.poses) >= n, probe.poll)
        # a new publisher process, the log from its start again: the node restarts the run
        _play(env, log, "--rate", "4", "--duration", "4")
        assert wait_until(lambda: len(probe.statuses) > n + 5, probe.poll)
    finally:
        code, err = interrupt(node)
        probe.poll()
        probe.close()
    assert code == 0, err
    assert "Traceback" not in err and "restarts: 1 (time)" in err
    first = _poses(probe.poses[:n])
    dist, ang = _against(ref, first)
    assert len(dist) == n
    assert dist.max() < 1e-5 and ang.max() < 1e-5     # float32 on the wire, else identical
    again = _poses(probe.poses[n:])
    dist2, _ = _against(ref, again)
    assert len(dist2) > 5 and dist2.max() < 1e-5       # the restarted run: the same poses
    grid = probe.maps[0]
    assert grid.header.frame_id == "map" and grid.info.resolution == pytest.approx(0.05)
    assert len(grid.data) == grid.info.width * grid.info.height and 100 in grid.data
    status = json.loads(probe.statuses[n - 1].data)
    assert status["state"] == "tracking" and status["scans_processed"] == n
    assert status["dropped_old"] == 0 and status["dropped_behind"] == 0
    assert 0 < status["coverage"] <= 1 and status["matched"] >= status["used"] > 0
    tf = probe.transforms[-1].transforms[0]
    assert (tf.header.frame_id, tf.child_frame_id) == ("map", "odom")
    live = read_trajectory(tmp_path / "live.csv")          # finished at SIGINT
    assert len(live["t"]) == len(probe.poses)
    from lfcs.io.recording.mcap_reader import recording_summary

    assert recording_summary(tmp_path / "live.mcap")["/scan"][0] == len(probe.poses)


def test_initialpose_reinitialises_the_filter(office, monkeypatch):
    d, log, ref = office
    env = loopback_env(monkeypatch)
    probe = Probe()
    node = _node(env, d, "--foxglove", "0")
    try:
        _play(env, log, "--rate", "4", "--duration", "6")
        assert wait_until(lambda: len(probe.poses) > 10, probe.poll)
        url = wait_ready(node, "Foxglove live view on ")[-1].split()[-1]
        assert url.startswith("ws://127.0.0.1:")               # loopback unless told
        frames = websocket_text_frames(int(url.rsplit(":", 1)[1]))
        advertised = {c["topic"] for f in frames if f.get("op") == "advertise"
                      for c in f["channels"]}
        from lfcs.io.recording.mcap_writer import TOPICS

        assert advertised == {t for t in TOPICS if not t.startswith("/truth")}
        i = len(ref["t"]) - 1
        target = (float(ref["x"][i]) + 1.0, float(ref["y"][i]), float(ref["theta"][i]))
        msg = probe.msgs.PoseWithCovarianceStamped()
        msg.header.frame_id = "map"
        msg.pose.pose.position.x, msg.pose.pose.position.y = target[:2]
        msg.pose.pose.orientation.z = math.sin(target[2] / 2)
        msg.pose.pose.orientation.w = math.cos(target[2] / 2)
        msg.pose.covariance = [0.0] * 36
        for j, v in ((0, 1e-4), (7, 1e-4), (35, 1e-5)):
            msg.pose.covariance[j] = v
        before = len(probe.poses)
        probe.initial.write(msg)
        _play(env, log, "--rate", "4", "--start", "6.5", "--duration", "1")
        assert wait_until(lambda: len(probe.poses) > before, probe.poll)
    finally:
        code, err = interrupt(node, sig=15)       # SIGTERM: as clean as SIGINT
        probe.close()
    assert code == 0, err
    assert "1 (/initialpose)" in err
    p = probe.poses[before].pose.pose.position
    assert math.hypot(p.x - target[0], p.y - target[1]) < 0.3    # restarted there
