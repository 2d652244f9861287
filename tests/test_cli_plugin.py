"""``lfcs plugin new``: the newcomer's path, for every kind.

new -> install (``pip install --target``, no network) -> the plugin's own tests
pass -> ``lfcs plugins`` lists it -> ``lfcs run`` uses it by name.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from conftest import ROOT, assert_user_error, run_cli

from lfcs.cli.plugin_templates import KINDS

#: kind -> the pipeline config that uses the component by name (None: not a pipeline part)
CONFIGS = {
    "filter": '[[filters]]\nname = "{name}"\n',
    "extractor": 'filters = []\n[extractor]\nname = "{name}"\n',
    "matcher": 'filters = []\n[matcher]\nname = "{name}"\n',
    "gate": 'filters = []\n[gate]\nname = "{name}"\n',
    "motion": 'filters = []\n[motion]\nname = "{name}"\n',
    "reader": None,
    "command": None,
}


@pytest.fixture(scope="module")
def office_map(tmp_path_factory):
    out = tmp_path_factory.mktemp("map") / "map.json"
    result = run_cli("convert", ROOT / "maps" / "office.dxf", "--layer-config",
                     ROOT / "maps" / "office-layers.toml", "-o", out)
    assert result.code == 0, result
    return out


def _install(dist, target):
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                           "--no-build-isolation", "--no-index", "--target", str(target),
                           str(dist)], capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(KINDS))
def test_new_install_test_list_and_use(tmp_path, office_map, kind):
    name = f"my-{kind}"
    made = run_cli("plugin", "new", name, "--kind", kind, "-o", tmp_path)
    assert made.code == 0, made
    dist = tmp_path / f"lfcs-{name}"
    site = tmp_path / "site"
    _install(dist, site)
    env = {"PYTHONPATH": str(site)}
    own = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                          "-p", "no:xdist", "tests"], cwd=dist, capture_output=True, text=True,
                         env={**os.environ, **env}, timeout=1800)
    assert own.returncode == 0, own.stdout[-3000:]
    listing = run_cli("plugins", env=env)
    row = next(line for line in listing.out.splitlines() if line.startswith(f"{name} "))
    assert f"lfcs-{name} 0.1.0" in row and name in row.split("0.1.0", 1)[1], listing
    if CONFIGS[kind] is not None:
        config = tmp_path / "cfg.toml"
        config.write_text(CONFIGS[kind].format(name=name))
        run = run_cli("run", "--map", office_map, "--log", ROOT / "maps" / "office-walk.jsonl.gz",
                      "--height", "2.0", "--config", config, "--out", tmp_path / "t.csv", env=env)
        assert run.code == 0 and "lost scans: 0" in run.out, run
    elif kind == "command":
        used = run_cli(name, office_map, env=env)
        assert used.code == 0 and used.out.strip().endswith(" lines"), used


def test_new_refuses_an_existing_folder_and_bad_names(tmp_path):
    assert run_cli("plugin", "new", "x", "--kind", "gate", "-o", tmp_path).code == 0
    before = sorted(p.name for p in (tmp_path / "lfcs-x").rglob("*"))
    assert_user_error(run_cli("plugin", "new", "x", "--kind", "gate", "-o", tmp_path),
                      "lfcs-x: already exists")
    assert sorted(p.name for p in (tmp_path / "lfcs-x").rglob("*")) == before
    bad = run_cli("plugin", "new", "Bad_Name", "--kind", "gate", "-o", tmp_path)
    assert bad.code == 2 and "Traceback" not in bad.err
    assert_user_error(run_cli("plugin", "new", "y", "--kind", "gate", "-o", tmp_path / "no"),
                      "output folder does not exist")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lfcs-x"]


def test_new_never_doubles_the_prefix(tmp_path):
    res = run_cli("plugin", "new", "lfcs-spike", "--kind", "filter", "-o", tmp_path)
    assert res.code == 0, res
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lfcs-spike"]
    assert 'name = "lfcs-spike"' in (tmp_path / "lfcs-spike" / "pyproject.toml").read_text()
    assert (tmp_path / "lfcs-spike" / "lfcs_spike" / "__init__.py").is_file()
    assert run_cli("plugin", "new", "lfcs-", "--kind", "filter", "-o", tmp_path).code == 2
