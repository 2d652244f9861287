"""TUM trajectories (``lfcs run -o x.tum``): known answers, bad lines, evo reads them, and
``lfcs evaluate`` reads them back."""

import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import run_cli

from lfcs.errors import InputError
from lfcs.io.logs.jsonl_log import write_jsonl_log
from lfcs.io.maps.mapjson import write_map
from lfcs.io.trajectories.trajectory import read_trajectory, trajectory_writer
from lfcs.io.trajectories.truth import write_truth_csv
from lfcs.io.trajectories.tum import quaternion_yaw, yaw_quaternion
from lfcs.localization.records import Estimate
from lfcs.simulation import simple as sm


def _estimate(t, x, y, theta):
    return Estimate(t, x, y, theta, np.eye(3) * 1e-4, 3, 2, 1.5, False)


@pytest.mark.parametrize("theta, q", [(0.0, (0, 0, 0, 1)),
                                      (math.pi / 2, (0, 0, math.sqrt(0.5), math.sqrt(0.5))),
                                      (math.pi, (0, 0, 1, 0)),
                                      (-math.pi / 2, (0, 0, -math.sqrt(0.5), math.sqrt(0.5)))])
def test_yaw_quaternion_known_answers(theta, q):
    assert yaw_quaternion(theta) == pytest.approx(q, abs=1e-15)
    assert quaternion_yaw(*yaw_quaternion(theta)) == pytest.approx(theta, abs=1e-12)


def test_round_trip_by_suffix(tmp_path):
    rows = [(0.0, 1.0, 2.0, 0.3), (0.25, 1.5, 2.25, -3.0), (0.5, -4.0, 1e-3, 3.1)]
    path = tmp_path / "run.tum"
    with trajectory_writer(path) as write:
        for r in rows:
            write(_estimate(*r))
    lines = path.read_text().splitlines()
    assert lines[0] == "# timestamp tx ty tz qx qy qz qw" and len(lines) == 4
    assert all(len(line.split(" ")) == 8 for line in lines[1:])
    back = read_trajectory(path)
    assert np.array_equal(back["t"], [r[0] for r in rows])
    assert np.array_equal(back["x"], [r[1] for r in rows])
    assert back["theta"] == pytest.approx([r[3] for r in rows], abs=1e-12)


@pytest.mark.parametrize("line, needle", [
    ("0 1 2 0 0 0 0", "line 2: a TUM pose has 8 fields"),
    ("0 1 2 0 0 0 x 1", "line 2: TUM fields must be numbers"),
    ("0 nan 2 0 0 0 0 1", "line 2: non-finite"),
    ("0 1 2 0 0 0 0.5 0.5", "line 2: the quaternion is not a unit quaternion")])
def test_bad_lines_name_the_file_and_line(tmp_path, line, needle):
    path = tmp_path / "bad.tum"
    path.write_text(f"# comment\n{line}\n")
    with pytest.raises(InputError, match=needle) as info:
        read_trajectory(path)
    assert info.value.path == str(path)


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    d = tmp_path_factory.mktemp("tum")
    rng = np.random.default_rng(5)
    room = sm.room_map()
    path = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6)], step=0.05)
    events, truth = sm.simulate_log(room, path, sm.drifting_odometry(path, rng=rng), rng=rng,
                                    scan_every=3)
    write_map(room, d / "room.json")
    write_jsonl_log(d / "run.jsonl", events)
    stamps = [e.scan.stamp for e in events if type(e).__name__ == "ScanEvent"]
    write_truth_csv(d / "truth.csv", [(t, *p) for t, p in zip(stamps, truth)])
    pose = ",".join(map(str, truth[0]))
    for name in ("run.csv", "run.tum"):
        res = run_cli("run", "--map", d / "room.json", "--log", d / "run.jsonl", "--out",
                      d / name, "--initial-pose", pose, "-q")
        assert res.code == 0, res
    return d


def test_evaluate_reads_tum_as_it_reads_the_csv(walk):
    csv_res = run_cli("evaluate", walk / "run.csv", "--truth", walk / "truth.csv")
    tum_res = run_cli("evaluate", walk / "run.tum", "--truth", walk / "truth.csv")
    assert csv_res.code == 0 and tum_res.code == 0, (csv_res, tum_res)
    assert "absolute" in tum_res.out and tum_res.out.splitlines()[1:] == csv_res.out.splitlines()[1:]


def test_evo_reads_the_tum_file(walk):
    pytest.importorskip("evo", reason="evo (pip install evo) not installed")
    from evo.tools.file_interface import read_tum_trajectory_file

    traj = read_tum_trajectory_file(str(walk / "run.tum"))
    ours = read_trajectory(walk / "run.csv")
    assert np.array_equal(traj.timestamps, ours["t"])
    assert np.array_equal(traj.positions_xyz[:, 0], ours["x"])
    assert np.array_equal(traj.positions_xyz[:, 1], ours["y"])
    yaw = quaternion_yaw(traj.orientations_quat_wxyz[:, 1], traj.orientations_quat_wxyz[:, 2],
                         traj.orientations_quat_wxyz[:, 3], traj.orientations_quat_wxyz[:, 0])
    assert yaw == pytest.approx(ours["theta"], abs=1e-9)
    # evo_traj, the command, on the same file (installed beside evo's package)
    evo_traj = Path(sys.executable).with_name("evo_traj")
    if not evo_traj.exists():
        evo_traj = shutil.which("evo_traj")
    proc = subprocess.run([str(evo_traj), "tum", str(walk / "run.tum")],
                          capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0 and f"{len(ours['t'])} poses" in proc.stdout, proc
