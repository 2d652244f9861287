"""The sample third-party plugin ``plugins/lfcs-ransac``, pip-installed for real.

One virtual environment per test session (``--system-site-packages``, so it
sees lfcs and its dependencies; no network: ``--no-deps --no-build-isolation``)
is shared by every xdist worker through a lock file.  The plugin is then
found through its entry point, listed by ``lfcs plugins``, used by name from a
TOML pipeline config on a simulated JSON-lines log, and its own tests (which
call the conformance kit) pass in that environment.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT, run_cli

PLUGIN_SRC = ROOT / "plugins" / "lfcs-ransac"


def _run(python, *args, cwd=None, env=None, timeout=240):
    return subprocess.run([str(python), *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout, stdin=subprocess.DEVNULL,
                          env={**os.environ, "COLUMNS": "200", **(env or {})})


def _build_venv(where: Path) -> Path:
    venv = where / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip",
                    str(venv)], check=True, timeout=120)
    src = where / "lfcs-ransac"  # build from a copy: no build/ or egg-info in the tree
    shutil.copytree(PLUGIN_SRC, src, ignore=shutil.ignore_patterns("build", "*.egg-info",
                                                                   "__pycache__"))
    python = venv / "bin" / "python"
    proc = _run(python, "-m", "pip", "install", "--no-deps", "--no-build-isolation",
                "--no-index", "-q", str(src))
    assert proc.returncode == 0, proc.stderr[-3000:]
    return python


@pytest.fixture(scope="module")
def venv_python(tmp_path_factory) -> Path:
    """The venv's python; built once per session even with several xdist workers."""
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return _build_venv(tmp_path_factory.mktemp("sample-plugin"))
    shared = tmp_path_factory.getbasetemp().parent / "sample-plugin"
    shared.mkdir(exist_ok=True)
    with open(shared / "lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        python = shared / "venv" / "bin" / "python"
        if not (shared / "done").exists():
            python = _build_venv(shared)
            (shared / "done").write_text("ok")
        return python


def test_installed_plugin_is_listed_with_its_distribution(venv_python):
    result = _run(venv_python, "-m", "lfcs.cli.main", "plugins", "--json")
    assert result.returncode == 0, result.stderr
    rows = {r["plugin"]: r for r in json.loads(result.stdout)}
    assert rows["ransac"] == {"plugin": "ransac", "distribution": "lfcs-ransac 0.1.0",
                              "blocked": False, "provides": {"extractors": ["ransac"]}}
    table = _run(venv_python, "-m", "lfcs.cli.main", "plugins")
    line = next(l for l in table.stdout.splitlines() if l.startswith("ransac "))
    assert "lfcs-ransac 0.1.0" in line and "extractors: ransac" in line
    # the main environment does not have it: the venv's install is what provides it
    assert "ransac" not in {r["plugin"] for r in json.loads(run_cli("plugins", "--json").out)}


def test_installed_plugin_can_be_blocked(venv_python):
    result = _run(venv_python, "-m", "lfcs.cli.main", "plugins", "--block", "ransac")
    line = next(l for l in result.stdout.splitlines() if l.startswith("ransac "))
    assert "lfcs-ransac 0.1.0" in line and line.endswith("blocked")


RUN_SCRIPT = textwrap.dedent("""
    import json, sys
    from lfcs.config import load_config
    from lfcs.io.mapjson import read_map
    from lfcs.pipeline import Pipeline
    from lfcs.plugins import load_registries

    config_path, map_path, log_path = sys.argv[1:4]
    registries = load_registries()
    config = load_config(config_path)
    pipeline = Pipeline.from_config(read_map(map_path), config, registries, source=config_path)
    extractor = pipeline.extractor[3]
    reader = registries.log_readers.create("jsonl")
    records = list(pipeline.run(reader.read(log_path)))
    print(json.dumps({"extractor": type(extractor).__module__, "seed": extractor.params.seed,
                      "plugin": pipeline.extractor[0], "scans": len(records),
                      "extracted": sum(r.n_extracted for r in records),
                      "matched": sum(r.n_matched for r in records),
                      "last": [records[-1].x, records[-1].y, records[-1].theta]}))
""")


@pytest.fixture(scope="module")
def simulated_run(tmp_path_factory):
    """A room map, a short drive's JSON-lines log and the true final pose."""
    from lfcs.io.jsonl_log import write_jsonl_log
    from lfcs.io.mapjson import write_map
    from lfcs.simulate import drifting_odometry, room_map, simulate_log, waypoint_trajectory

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


def test_used_by_name_from_a_pipeline_config(venv_python, simulated_run, tmp_path):
    where, n_scans, final = simulated_run
    config = tmp_path / "pipeline.toml"
    config.write_text('[extractor]\nname = "ransac"\nparams = { seed = 4, threshold = 0.04 }\n')
    script = tmp_path / "run.py"
    script.write_text(RUN_SCRIPT)
    proc = _run(venv_python, script, config, where / "room.json", where / "run.jsonl")
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = json.loads(proc.stdout)
    assert out["extractor"] == "lfcs_ransac" and out["plugin"] == "ransac" and out["seed"] == 4
    assert out["scans"] == n_scans and out["extracted"] >= 2 * n_scans and out["matched"] > n_scans
    assert np.hypot(out["last"][0] - final[0], out["last"][1] - final[1]) < 0.3


def test_unknown_when_blocked_names_the_alternatives(venv_python, simulated_run, tmp_path):
    where, _, _ = simulated_run
    config = tmp_path / "pipeline.toml"
    config.write_text('[extractor]\nname = "ransac"\n')
    script = tmp_path / "run.py"
    script.write_text(RUN_SCRIPT)
    proc = _run(venv_python, script, config, where / "room.json", where / "run.jsonl",
                env={"LFCS_BLOCK_PLUGINS": "ransac"})
    assert proc.returncode != 0
    assert "unknown extractor 'ransac'" in proc.stderr


def test_plugin_own_tests_pass_in_the_venv(venv_python):
    copy = venv_python.parents[2] / "lfcs-ransac"  # the copy it was built from
    proc = _run(venv_python, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist",
                copy / "tests", cwd=copy)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    assert " passed" in proc.stdout and "failed" not in proc.stdout
