"""``lfcs run`` through the CLI: outputs, summaries, bad input, real logs."""


import numpy as np
import pytest
from conftest import assert_user_error, run_cli, shared_file

from lfcs.io.logs.jsonl_log import write_jsonl_log
from lfcs.io.maps.mapjson import write_map
from lfcs.io.trajectories.trajectory import TRAJECTORY_COLUMNS, read_trajectory
from lfcs.linemap import LineMap
from lfcs.simulation import simple as sm


@pytest.fixture(scope="module")
def sim(tmp_path_factory):
    """A simulated room run: map JSON, JSON-lines log and the truth at each scan."""
    d = tmp_path_factory.mktemp("sim")
    rng = np.random.default_rng(11)
    room = sm.room_map()
    path = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6)], step=0.05)
    odo = sm.drifting_odometry(path, rng=rng)
    events, truth = sm.simulate_log(room, path, odo, rng=rng, scan_every=3)
    write_map(room, d / "room.json")
    write_jsonl_log(d / "run.jsonl", events)
    write_map(LineMap.empty(), d / "empty.json")
    # the same room whose pillar is only 1 m tall
    z = np.tile([-np.inf, np.inf], (len(room), 1))
    z[4:] = (0.0, 1.0)
    write_map(LineMap.from_faces(room.start, room.end, room.normal, z=z), d / "room_z.json")
    return d, truth, events


def test_run_writes_trajectory_png_and_summary(sim, tmp_path):
    d, truth, events = sim
    out, png = tmp_path / "traj.csv", tmp_path / "traj.png"
    res = run_cli("run", "--map", d / "room.json", "--log", d / "run.jsonl", "--out", out,
                  "--png", png, "--initial-pose", f"{truth[0][0] + 0.2},{truth[0][1] - 0.2},0.05")
    assert res.code == 0, res
    header = out.read_text().splitlines()[0].split(",")
    assert tuple(header) == TRAJECTORY_COLUMNS and header[:4] == ["t", "x", "y", "theta"]
    traj = read_trajectory(out)
    assert len(traj["t"]) == len(truth)
    err = np.hypot(traj["x"] - truth[:, 0], traj["y"] - truth[:, 1])
    assert err[5:].max() < 0.05 and traj["n_matched"].mean() >= 2 and not traj["lost"].any()
    assert (traj["cov_xx"] > 0).all() and (traj["cov_tt"] > 0).all()
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    n_odom = sum(1 for e in events if type(e).__name__ == "OdometryEvent")
    assert f"scans read: {len(truth)}, odometry messages read: {n_odom}" in res.out
    assert "mean matched lines:" in res.out and "lost scans: 0" in res.out


def test_height_keeps_only_the_faces_at_that_height(sim, tmp_path):
    d, truth, _ = sim
    matched = {}
    for h in ("0.5", "1.8"):
        out = tmp_path / f"t{h}.csv"
        res = run_cli("run", "--map", d / "room_z.json", "--log", d / "run.jsonl", "--out", out,
                      "--height", h, "-q", "--initial-pose", ",".join(map(str, truth[0])))
        assert res.code == 0 and res.out == "", res
        matched[h] = read_trajectory(out)["n_matched"]
    # above the pillar's top its faces are not in the map: the pillar's lines stay unmatched
    assert matched["1.8"].sum() < matched["0.5"].sum() and matched["1.8"].min() >= 1


@pytest.mark.parametrize("config, needles", [
    ("[extractor]\nname = 'split-and-marge'\n", ("unknown extractor", "did you mean 'split-and-merge'?")),
    ("[matcher.params]\nprobability = 'high'\n", ("matcher.params.probability",)),
    ("[ekf]\nupdate = 'parallel'\n", ("ekf.update",)),
    ("[[filters]]\nname = 'outliers'\n", ("unknown scan filter", "did you mean 'outlier'?")),
    ("[ekf\n", ("invalid TOML",))])
def test_bad_configs_are_one_line_errors(sim, tmp_path, config, needles):
    d, _, _ = sim
    cfg = tmp_path / "cfg.toml"
    cfg.write_text(config)
    out = tmp_path / "t.csv"
    res = run_cli("run", "--map", d / "room.json", "--log", d / "run.jsonl", "--out", out,
                  "--config", cfg)
    assert_user_error(res, str(cfg), *needles)
    assert not out.exists()


@pytest.mark.parametrize("args, needles", [
    (("--initial-pose", "1,2"), ("--initial-pose", "X,Y,THETA")),
    (("--log", "nope.clf"), ("nope.clf", "no such file")),
    (("--out", "no/such/dir/t.csv"), ("does not exist",))])
def test_bad_options(sim, tmp_path, args, needles):
    d, _, _ = sim
    base = {"--map": str(d / "room.json"), "--log": str(d / "run.jsonl"),
            "--out": str(tmp_path / "t.csv")}
    base.update(dict(zip(args[::2], args[1::2])))
    res = run_cli("run", *[v for kv in base.items() for v in kv], cwd=tmp_path)
    assert_user_error(res, *needles)


def test_global_start_finds_the_pose_and_excludes_an_initial_pose(sim, tmp_path):
    d, truth, events = sim
    # odometry in a frame 3 m and 90 deg away from the map's: only the map can place the robot
    from log_slices import compose, odometry_poses, with_odometry

    shift = np.array([3.0, -1.0, np.pi / 2])
    moved = [with_odometry(e, compose(shift, odometry_poses(e)))
             if odometry_poses(e) is not None else e for e in events]
    write_jsonl_log(tmp_path / "moved.jsonl", moved)
    out = tmp_path / "g.csv"
    res = run_cli("run", "--map", d / "room.json", "--log", tmp_path / "moved.jsonl", "--out",
                  out, "--global")
    assert res.code == 0, res
    assert "re-localized 1" in res.out
    traj = read_trajectory(out)
    assert traj["lost"][0] and not traj["lost"][-20:].any()
    # the rows before the global search confirmed a pose are flagged so in the CSV
    status = list(traj["status"])
    first = status.index("tracking")
    assert set(status[:first]) == {"unconfirmed"} and set(status[-20:]) == {"tracking"}
    assert f"unconfirmed: {first} (before --global confirmed a pose" in res.out
    err = np.hypot(traj["x"][-20:] - truth[-20:, 0], traj["y"][-20:] - truth[-20:, 1])
    assert err.max() < 0.1
    res = run_cli("run", "--map", d / "room.json", "--log", tmp_path / "moved.jsonl", "--out",
                  tmp_path / "h.csv", "--global", "--initial-pose", "1,2,0")
    assert_user_error(res, "--global and --initial-pose")
    assert not (tmp_path / "h.csv").exists()


def carmen(lines):
    return "\n".join(lines) + "\n"


FLASER = "FLASER 4 1.0 1.1 1.2 1.3 {x} 0.0 0.0 {x} 0.0 0.0 {t} host {t}"
ODOM = "ODOM {x} 0.0 0.0 0.1 0.0 0.0 {t} host {t}"


def test_truncated_log_line_names_the_file(sim, tmp_path):
    d, _, _ = sim
    log = tmp_path / "cut.clf"
    log.write_text(carmen([ODOM.format(x=0.0, t=1.0), FLASER.format(x=0.0, t=1.1),
                           "FLASER 4 1.0 1.1"]))
    res = run_cli("run", "--map", d / "empty.json", "--log", log, "--out", tmp_path / "t.csv")
    assert_user_error(res, "cut.clf")
    assert not (tmp_path / "t.csv").exists()


def test_timestamps_going_backwards_skip_and_count_or_fail(sim, tmp_path):
    d, _, _ = sim
    log = tmp_path / "back.clf"
    log.write_text(carmen([ODOM.format(x=0.0, t=1.0), FLASER.format(x=0.0, t=1.1),
                           ODOM.format(x=0.1, t=0.5), FLASER.format(x=0.1, t=1.3)]))
    res = run_cli("run", "--map", d / "empty.json", "--log", log, "--out", tmp_path / "t.csv")
    assert res.code == 0, res
    assert "1 event(s) going back in time" in res.out
    cfg = tmp_path / "strict.toml"
    cfg.write_text("[log]\non_time_backwards = 'error'\n")
    res = run_cli("run", "--map", d / "empty.json", "--log", log, "--out", tmp_path / "u.csv",
                  "--config", cfg)
    assert_user_error(res, "back.clf", "timestamps go backwards")


class _Raising:
    def apply(self, scan, motion=None):
        raise ZeroDivisionError("division by zero in my filter")


class BadPlugin:
    """A third-party plugin whose scan filter crashes."""

    from lfcs.plugins.hookspecs import hookimpl

    @staticmethod
    @hookimpl
    def lfcs_register_scan_filters(registry):
        registry.register("crashy", lambda params: _Raising())


def test_a_plugin_that_raises_is_named_without_traceback(sim, tmp_path, monkeypatch, capsys):
    import lfcs.plugins.manager
    from lfcs.cli.main import main

    d, _, _ = sim
    original = lfcs.plugins.manager.get_plugin_manager
    monkeypatch.setattr(lfcs.plugins.manager, "get_plugin_manager",
                        lambda block=(), extra_plugins=(): original(block, (BadPlugin,)))
    cfg = tmp_path / "c.toml"
    cfg.write_text("[[filters]]\nname = 'crashy'\n")
    with pytest.raises(SystemExit) as exit_info:
        main(["run", "--map", str(d / "room.json"), "--log", str(d / "run.jsonl"),
              "--out", str(tmp_path / "t.csv"), "--config", str(cfg), "-q"])
    err = capsys.readouterr().err
    assert exit_info.value.code == 2 and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert "scan filter 'crashy' raised ZeroDivisionError" in err
    assert not (tmp_path / "t.csv").exists()


#: what reading a whole log needs of ``run``: on an empty map the trials a scan the map does
#: not explain gets (alternatives, the sign test, the key scan, recovery) cost 2.6x the reading
READ_ONLY_RUN = """[monitor]
realign = false
sign_test = false
scan_step = false
[recovery]
enabled = false
"""


@pytest.mark.realdata
@pytest.mark.slow  # each reads a whole real log and extracts every scan: 4-8 s wall
@pytest.mark.parametrize("log, scans, odometry", [
    ("logs/intel.clf.gz", 13631, 26915),
    ("logs/aces.clf.gz", 7374, 7375),
    ("bags/intel.bag", 13631, 26915)])
def test_real_logs_read_every_scan_and_odometry_message(sim, tmp_path, log, scans, odometry):
    d, _, _ = sim
    path = shared_file(log)
    out, cfg = tmp_path / "t.csv", tmp_path / "read.toml"
    cfg.write_text(READ_ONLY_RUN)
    res = run_cli("run", "--map", d / "empty.json", "--log", path, "--out", out, "--config", cfg)
    assert res.code == 0, res
    assert f"scans read: {scans}, odometry messages read: {odometry}" in res.out
    assert len(out.read_text().splitlines()) == scans + 1
