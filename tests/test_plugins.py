"""The plugin manager, blocking, broken plugins and ``lfcs plugins``."""

from __future__ import annotations

import json
import textwrap

import pytest
from conftest import assert_user_error, run_cli

from lfcs.errors import PluginError
from lfcs.hookspecs import hookimpl
from lfcs.plugins import BLOCK_ENV, get_plugin_manager, load_registries

BUILTIN_FILTERS = ["deskew", "outlier", "range-gate"]


def test_fresh_manager_and_registries_per_call():
    pm1, pm2 = get_plugin_manager(), get_plugin_manager()
    assert pm1 is not pm2
    r1, r2 = load_registries(pm1), load_registries(pm2)
    assert r1.scan_filters is not r2.scan_filters
    r1.scan_filters.register("extra", lambda p: None)
    assert "extra" in r1.scan_filters and "extra" not in r2.scan_filters
    assert "extra" not in load_registries().scan_filters


def test_builtins_are_registered_directly_not_through_entry_points():
    import importlib.metadata

    from lfcs.builtins import BUILTIN_PLUGINS

    pm = get_plugin_manager()
    names = dict(pm.list_name_plugin())
    assert set(BUILTIN_PLUGINS) <= set(names)
    own = [ep for ep in importlib.metadata.distribution("lfcs").entry_points if ep.group == "lfcs"]
    assert own == []
    registries = load_registries(pm)
    assert registries.scan_filters.names() == BUILTIN_FILTERS
    assert {s.plugin for s in registries.scan_filters} == {"lfcs-scan-filters"}
    assert registries.log_readers.get("ros1-bag").plugin == "lfcs-bag-readers"
    assert registries.log_readers.get("jsonl").plugin == "lfcs-log-readers"


def test_blocking_every_plugin_keeps_the_cli_commands():
    from lfcs.builtins import BUILTIN_PLUGINS
    from lfcs.cli.main import COMMAND_MODULES, build_cli

    cli = build_cli(block=tuple(BUILTIN_PLUGINS))
    assert len(cli.commands) == len(COMMAND_MODULES)
    args = [a for name in BUILTIN_PLUGINS for a in ("--block", name)]
    result = run_cli(*args, "--help")
    assert result.code == 0 and "convert" in result.out and "run" in result.out, result


def test_block_by_name_and_by_environment(monkeypatch):
    blocked = load_registries(block=("lfcs-scan-filters",))
    assert len(blocked.scan_filters) == 0 and "ros1-bag" in blocked.log_readers
    monkeypatch.setenv(BLOCK_ENV, "lfcs-bag-readers, lfcs-scan-filters")
    pm = get_plugin_manager()
    assert pm.is_blocked("lfcs-bag-readers") and pm.is_blocked("lfcs-scan-filters")
    regs = load_registries(pm)
    assert "ros1-bag" not in regs.log_readers and len(regs.scan_filters) == 0


class DuplicateFilter:
    @hookimpl
    def lfcs_register_scan_filters(self, registry):
        registry.register("range-gate", lambda params: None)


class RaisingPlugin:
    @hookimpl
    def lfcs_register_extractors(self, registry):
        raise RuntimeError("cannot find my model file")


def test_duplicate_names_are_an_error_naming_both():
    pm = get_plugin_manager()
    pm.register(DuplicateFilter(), name="my-filters")
    with pytest.raises(PluginError, match="scan filter 'range-gate' is already registered by") as info:
        load_registries(pm)
    assert {info.value.plugin, str(info.value).rsplit(" ", 1)[-1].strip("'")} == \
        {"my-filters", "lfcs-scan-filters"}


def test_plugin_raising_at_registration_is_named():
    pm = get_plugin_manager()
    pm.register(RaisingPlugin(), name="raiser")
    with pytest.raises(PluginError, match=r"plugin 'raiser': lfcs_register_extractors raised "
                                          r"RuntimeError\('cannot find my model file'\)"):
        load_registries(pm)


def test_unknown_component_lists_available():
    from lfcs.errors import UnknownComponentError

    with pytest.raises(UnknownComponentError, match=r"unknown scan filter 'range_gate' \(available: "
                                                    r"deskew, outlier, range-gate\); did you mean 'range-gate'"):
        load_registries().scan_filters.create("range_gate")


# ---------------------------------------------------------------------- CLI
def fake_distribution(site, name, module_source, version="9.9"):
    """A distribution on ``site`` (put on PYTHONPATH) with one ``lfcs`` entry point."""
    module = name.replace("-", "_")
    info = site / f"{module}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    (info / "entry_points.txt").write_text(f"[lfcs]\n{name.removeprefix('lfcs-')} = {module}\n")
    (site / f"{module}.py").write_text(textwrap.dedent(module_source))
    return {"PYTHONPATH": str(site)}


def test_cli_lists_plugins_distributions_and_provides():
    result = run_cli("plugins", "--verbose")
    assert result.code == 0, result
    table, _, details = result.out.partition("\n\n")
    rows = {line.split()[0]: line for line in table.splitlines()[1:]}
    assert "lfcs 0.1.0" in rows["lfcs-scan-filters"]
    assert "scan filters: deskew, outlier, range-gate" in rows["lfcs-scan-filters"]
    assert "log readers: ros1-bag, ros2-bag" in rows["lfcs-bag-readers"]
    assert "log readers: carmen, jsonl, scans-text" in rows["lfcs-log-readers"]
    assert "  ros1-bag (lfcs-bag-readers) [.bag]: ROS 1 bags" in details
    assert "      min_range = 0.0  shortest kept range, metres" in details


def test_cli_json_and_blocking(tmp_path):
    result = run_cli("plugins", "--json", "--block", "lfcs-bag-readers")
    assert result.code == 0, result
    rows = {r["plugin"]: r for r in json.loads(result.out)}
    assert rows["lfcs-bag-readers"]["blocked"] is True
    assert rows["lfcs-bag-readers"]["distribution"] == "lfcs 0.1.0"
    assert rows["lfcs-scan-filters"]["provides"] == {"scan filters": BUILTIN_FILTERS}
    env_blocked = run_cli("--block", "lfcs-gates", "plugins", env={BLOCK_ENV: "lfcs-matchers"})
    lines = {line.split()[0]: line for line in env_blocked.out.splitlines()[1:]}
    assert lines["lfcs-gates"].endswith("blocked") and lines["lfcs-matchers"].endswith("blocked")


def test_cli_third_party_plugin_listed_with_its_distribution(tmp_path):
    env = fake_distribution(tmp_path, "lfcs-median", """
        from lfcs.hookspecs import hookimpl

        @hookimpl
        def lfcs_register_scan_filters(registry):
            registry.register("median3", lambda params: None)
        """, version="2.1.0")
    result = run_cli("plugins", env=env)
    assert result.code == 0, result
    line = next(l for l in result.out.splitlines() if l.startswith("median "))
    assert "lfcs-median 2.1.0" in line and "scan filters: median3" in line


def test_cli_plugin_raising_at_import_is_named(tmp_path):
    env = fake_distribution(tmp_path, "lfcs-broken", "raise ImportError('needs libfoo')\n")
    assert_user_error(run_cli("plugins", env=env), "plugin 'broken'", "needs libfoo")
    # blocking it by name gets lfcs working again, and it is shown as blocked
    result = run_cli("plugins", env={**env, BLOCK_ENV: "broken"})
    assert result.code == 0, result
    line = next(l for l in result.out.splitlines() if l.startswith("broken "))
    assert "lfcs-broken 9.9" in line and line.endswith("blocked")


@pytest.mark.parametrize("name, hook, argument, error, probe", [
    ("raiser", "lfcs_register_matchers", "registry", 'KeyError("no such index")', "plugins"),
    ("badcli", "lfcs_register_commands", "cli", 'ValueError("bad command")', "--help"),
])
def test_cli_plugin_raising_in_a_hook_is_named(tmp_path, name, hook, argument, error, probe):
    env = fake_distribution(tmp_path, f"lfcs-{name}", f"""
        from lfcs.hookspecs import hookimpl

        @hookimpl
        def {hook}({argument}):
            raise {error}
        """)
    assert_user_error(run_cli(probe, env=env), f"plugin '{name}'", hook, f"--block {name}")
    result = run_cli("--block", name, "plugins", env=env)  # the hint works
    assert result.code == 0, result
    assert next(l for l in result.out.splitlines() if l.startswith(f"{name} ")).endswith("blocked")
