import importlib.util

from conftest import ROOT, run_cli


def load_generator():
    spec = importlib.util.spec_from_file_location("maps_generate", ROOT / "maps" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_samples_are_what_the_generator_writes():
    for name, data in load_generator().outputs().items():
        path = ROOT / "maps" / name
        assert path.exists(), f"{path} missing: run python maps/generate.py"
        assert path.read_bytes() == data, f"{path} is stale: run python maps/generate.py"


def test_generator_script_writes_the_samples(tmp_path):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, str(ROOT / "maps" / "generate.py"), str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "l-office-layers.toml", "l-office.dxf", "office-layers.toml", "office-segments.json",
        "office-walk-truth.csv", "office-walk.jsonl.gz", "office.dxf"]
    assert (tmp_path / "office.dxf").read_bytes() == (ROOT / "maps" / "office.dxf").read_bytes()


def test_samples_are_valid():
    from lfcs.io.plans.segments_json import read_segments_json
    from lfcs.mapping.layers import read_layer_config

    assert len(read_layer_config(ROOT / "maps" / "office-layers.toml").rules) == 6
    assert len(read_segments_json(ROOT / "maps" / "office-segments.json")) == 8
    result = run_cli("validate", ROOT / "maps" / "office.dxf")
    assert result.code == 0 and result.out.startswith("OK: "), result


def test_localizing_the_sample_walk_beats_odometry(tmp_path):
    """The README tour: convert the office, run the EKF on the simulated walk at 2 m."""
    import numpy as np

    from lfcs.io.logs.jsonl_log import read_jsonl_log
    from lfcs.scans.scan import OdometryEvent, ScanEvent

    m = tmp_path / "office.json"
    assert run_cli("convert", ROOT / "maps" / "office.dxf", "--layer-config",
                   ROOT / "maps" / "office-layers.toml", "-o", m, "-q").code == 0
    traj = tmp_path / "walk.csv"
    r = run_cli("run", "--map", m, "--log", ROOT / "maps" / "office-walk.jsonl.gz",
                "--height", "2.0", "--out", traj)
    assert r.code == 0, r
    est = np.genfromtxt(traj, delimiter=",", names=True)
    truth = np.genfromtxt(ROOT / "maps" / "office-walk-truth.csv", delimiter=",", names=True)
    assert len(est) == len(truth) == 420
    err = np.hypot(est["x"] - truth["x"], est["y"] - truth["y"])
    odom, last = [], None
    for event in read_jsonl_log(ROOT / "maps" / "office-walk.jsonl.gz"):
        if isinstance(event, OdometryEvent):
            last = event.pose
        elif isinstance(event, ScanEvent):
            odom.append(last[:2])
    odom_err = np.hypot(*(np.array(odom) - np.column_stack([truth["x"], truth["y"]])).T)
    assert err.mean() < 0.2 * odom_err.mean(), (err.mean(), odom_err.mean())
    # the README's figures, at the precision they are printed there
    readme = (ROOT / "README.md").read_text()
    figures = (f"mean position error is {round(err.mean() * 1000)} mm "
               f"(max {round(err.max() * 1000)} mm) against {odom_err.mean():.1f} m for odometry")
    assert figures in " ".join(readme.split()), figures
    assert (round(err.mean() * 1000), round(err.max() * 1000), round(odom_err.mean(), 1)) \
        == (7, 25, 1.9)
    matched = est["n_matched"].mean()
    assert round(matched) == 5 and "about 5 lines matched per scan" in " ".join(readme.split())
    assert f"mean matched lines: {matched:.2f} per scan" in r.out, r


def test_readme_describes_the_sample_walk():
    """84 s, 180-degree scans, 420 scans and 840 odometry messages (README tour)."""
    import numpy as np

    from lfcs.io.logs.jsonl_log import read_jsonl_log
    from lfcs.scans.scan import OdometryEvent, ScanEvent

    events = list(read_jsonl_log(ROOT / "maps" / "office-walk.jsonl.gz"))
    scans = [e for e in events if isinstance(e, ScanEvent)]
    n_odom = sum(isinstance(e, OdometryEvent) for e in events)
    span = scans[-1].t - scans[0].t
    fov = {round(np.degrees(s.scan.angle_increment * (len(s.scan.ranges) - 1))) for s in scans}
    assert (len(scans), n_odom, round(span), fov) == (420, 840, 84, {180})
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert f"a simulated {round(span)} s walk" in readme and "180° scans at 2 m" in readme
