"""The sample third-party plugin ``plugins/lfcs-ransac``, pip-installed for real.

One virtual environment per test session (a ``.pth`` file adds the running
environment's site-packages, so it sees lfcs and its dependencies whether the
suite runs in a virtualenv or the system interpreter; no network:
``--no-deps --no-build-isolation``)
is shared by every xdist worker through a lock file.  The plugin is then
found through its entry point, listed by ``lfcs plugins``, used by name from a
TOML pipeline config by ``lfcs run`` on a simulated JSON-lines log, and its own
tests (which call the conformance kit) pass in that environment.
"""

from __future__ import annotations

import fcntl
import importlib.util
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, run_cli

PLUGIN_SRC = ROOT / "plugins" / "lfcs-ransac"
#: A developer may have installed the plugin in the main environment too.
MAIN_HAS_PLUGIN = importlib.util.find_spec("lfcs_ransac") is not None


def _run(python, *args, cwd=None, env=None, timeout=1800):
    return subprocess.run([str(python), *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout, stdin=subprocess.DEVNULL,
                          env={**os.environ, "COLUMNS": "200", **(env or {})})


def _site_dirs() -> list[str]:
    """The running interpreter's site-packages (a virtualenv's own, or the system's)."""
    import site
    import sysconfig

    dirs = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    dirs += [d for d in site.getsitepackages() if d not in dirs]
    return [d for d in dict.fromkeys(dirs) if os.path.isdir(d)]


def _build_venv(where: Path) -> Path:
    """A venv that sees the *running* environment's packages, with lfcs-ransac installed.

    ``--system-site-packages`` would expose the base interpreter's packages,
    not a virtualenv's (no lfcs, no wheel there): instead a ``.pth`` file
    adds the running interpreter's site-packages with ``site.addsitedir``
    (which also runs their ``.pth`` files, so an editable lfcs is found).
    """
    venv, src = where / "venv", where / "lfcs-ransac"
    for old in (venv, src):  # a previous, failed attempt
        shutil.rmtree(old, ignore_errors=True)
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True,
                   timeout=1800)
    python = venv / "bin" / "python"
    purelib = _run(python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])")
    lines = [f"import site; site.addsitedir({d!r})" for d in _site_dirs()]
    (Path(purelib.stdout.strip()) / "_lfcs_parent_env.pth").write_text("\n".join(lines) + "\n")
    # build from a copy: no build/ or egg-info in the tree
    shutil.copytree(PLUGIN_SRC, src, ignore=shutil.ignore_patterns("build", "*.egg-info",
                                                                   "__pycache__"))
    proc = _run(python, "-m", "pip", "install", "--no-deps", "--no-build-isolation",
                "--no-index", "--ignore-installed", "-q", str(src))
    assert proc.returncode == 0, proc.stderr[-3000:]
    return python


@pytest.fixture(scope="module")
def venv_python(tmp_path_factory) -> Path:
    """The venv's python; built once per session even with several xdist workers.

    A failed build is recorded, so every worker reports the same failure
    instead of tripping over the half-built environment.
    """
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return _build_venv(tmp_path_factory.mktemp("sample-plugin"))
    shared = tmp_path_factory.getbasetemp().parent / "sample-plugin"
    shared.mkdir(exist_ok=True)
    with open(shared / "lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        python = shared / "venv" / "bin" / "python"
        if (shared / "failed").exists():
            pytest.fail("building the plugin venv failed in another worker:\n"
                        + (shared / "failed").read_text())
        if not (shared / "done").exists():
            try:
                python = _build_venv(shared)
            except BaseException as exc:
                (shared / "failed").write_text(f"{type(exc).__name__}: {exc}")
                raise
            (shared / "done").write_text("ok")
        return python


def test_installed_plugin_is_listed_with_its_distribution(venv_python):
    result = _run(venv_python, "-m", "lfcs.cli.main", "plugins", "--json")
    assert result.returncode == 0, result.stderr
    rows = {r["plugin"]: r for r in json.loads(result.stdout)}
    assert rows["ransac"] == {"plugin": "ransac", "distribution": "lfcs-ransac 0.1.0",
                              "blocked": False, "broken": None,
                              "provides": {"extractors": ["ransac"]}}
    table = _run(venv_python, "-m", "lfcs.cli.main", "plugins")
    line = next(l for l in table.stdout.splitlines() if l.startswith("ransac "))
    assert "lfcs-ransac 0.1.0" in line and "extractors: ransac" in line
    if not MAIN_HAS_PLUGIN:  # the venv's install is what provides it
        assert "ransac" not in {r["plugin"] for r in json.loads(run_cli("plugins", "--json").out)}


def test_installed_plugin_can_be_blocked(venv_python):
    result = _run(venv_python, "-m", "lfcs.cli.main", "plugins", "--block", "ransac")
    line = next(l for l in result.stdout.splitlines() if l.startswith("ransac "))
    assert "lfcs-ransac 0.1.0" in line and line.endswith("blocked")


@pytest.fixture(scope="module")
def simulated_run(tmp_path_factory):
    """A room map, a short drive's JSON-lines log and the true final pose."""
    from lfcs.io.logs.jsonl_log import write_jsonl_log
    from lfcs.io.maps.mapjson import write_map
    from lfcs.simulation.simple import (drifting_odometry, room_map, simulate_log,
                                            waypoint_trajectory)

    where = tmp_path_factory.mktemp("sim")
    rng = np.random.default_rng(5)
    linemap = room_map()
    truth = waypoint_trajectory([(2.0, 2.0), (6.0, 2.0), (6.0, 4.0)], step=0.1)
    odom = drifting_odometry(truth, rng=rng)
    events, _ = simulate_log(linemap, truth, odom, rng=rng, scan_every=2)
    write_map(linemap, where / "room.json")
    write_jsonl_log(where / "run.jsonl", events)
    n_scans = sum(type(e).__name__ == "ScanEvent" for e in events)
    return where, n_scans, truth[-1]


def test_lfcs_run_with_the_plugin_named_in_the_config(venv_python, simulated_run, tmp_path):
    where, n_scans, final = simulated_run
    config = tmp_path / "ransac.toml"
    config.write_text('[extractor]\nname = "ransac"\nparams = { seed = 2 }\n')
    out = tmp_path / "traj.csv"
    proc = _run(venv_python, "-m", "lfcs.cli.main", "run", "--map", where / "room.json",
                "--log", where / "run.jsonl", "--config", config, "--out", out, "-q")
    assert proc.returncode == 0, proc.stderr[-3000:]
    header, *rows = [line.split(",") for line in out.read_text().splitlines()]
    assert header[:4] == ["t", "x", "y", "theta"] and len(rows) == n_scans
    col = {name: i for i, name in enumerate(header)}
    assert sum(int(r[col["n_extracted"]]) for r in rows) >= 2 * n_scans
    last = rows[-1]
    assert math.hypot(float(last[1]) - final[0], float(last[2]) - final[1]) < 0.3
    if MAIN_HAS_PLUGIN:
        return
    # the same config in the main environment, where lfcs-ransac is not installed
    missing = run_cli("run", "--map", where / "room.json", "--log", where / "run.jsonl",
                      "--config", config, "--out", tmp_path / "other.csv", "-q")
    assert missing.code == 2 and "unknown extractor 'ransac'" in missing.err
    assert not (tmp_path / "other.csv").exists()


def test_blocked_plugin_is_an_unknown_component(venv_python, simulated_run, tmp_path):
    where, _, _ = simulated_run
    config = tmp_path / "pipeline.toml"
    config.write_text('[extractor]\nname = "ransac"\n')
    proc = _run(venv_python, "-m", "lfcs.cli.main", "run", "--map", where / "room.json",
                "--log", where / "run.jsonl", "--config", config, "--out", tmp_path / "t.csv",
                env={"LFCS_BLOCK_PLUGINS": "ransac"})
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr
    assert "unknown extractor 'ransac' (available: " in lines[0] and "pipeline.toml" in lines[0]


def test_plugin_own_tests_pass_in_the_venv(venv_python):
    copy = venv_python.parents[2] / "lfcs-ransac"  # the copy it was built from
    proc = _run(venv_python, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist",
                copy / "tests", cwd=copy)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    assert " passed" in proc.stdout and "failed" not in proc.stdout
