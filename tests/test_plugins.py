"""The plugin manager, blocking, broken plugins and ``lfcs plugins``."""

from __future__ import annotations

import json
import textwrap

import pytest
from conftest import ROOT, assert_user_error, run_cli

from lfcs.errors import PluginError
from lfcs.plugins.hookspecs import hookimpl
from lfcs.plugins.manager import BLOCK_ENV, get_plugin_manager, load_registries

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

    from lfcs.plugins.builtins import BUILTIN_PLUGINS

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
    from lfcs.cli.main import COMMAND_MODULES, build_cli
    from lfcs.plugins.builtins import BUILTIN_PLUGINS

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


def test_a_collision_is_an_error_only_when_the_name_is_used():
    pm = get_plugin_manager()
    pm.register(DuplicateFilter(), name="my-filters")
    regs = load_registries(pm)                      # loading is fine
    assert regs.scan_filters.create("outlier") is not None
    with pytest.raises(PluginError, match=r"plugin 'my-filters': scan filter 'range-gate' is "
                                          r"also registered by 'lfcs-scan-filters'; block one "
                                          r"\(--block my-filters:range-gate"):
        regs.scan_filters.create("range-gate")
    # blocking one of the two components resolves it
    fixed = load_registries(get_plugin_manager(block=("DuplicateFilter:range-gate",),
                                               extra_plugins=[DuplicateFilter()]))
    assert fixed.scan_filters.get("range-gate").plugin == "lfcs-scan-filters"


class OverridingFilter:
    @hookimpl
    def lfcs_register_scan_filters(self, registry):
        from lfcs.scans.filters import RangeGate, RangeGateParams

        registry.register("range-gate", RangeGate, params=RangeGateParams, override=True)


def test_a_plugin_may_override_a_builtin_explicitly():
    regs = load_registries(get_plugin_manager(extra_plugins=[OverridingFilter()]))
    assert regs.scan_filters.get("range-gate").plugin == "OverridingFilter"


def test_a_plugin_raising_at_registration_is_skipped_and_named():
    pm = get_plugin_manager()
    pm.register(RaisingPlugin(), name="raiser")
    regs = load_registries(pm)
    assert regs.broken == {"raiser": "lfcs_register_extractors raised RuntimeError: "
                                     "cannot find my model file"}
    assert regs.extractors.names() == ["split-and-merge"]


class WrongShape:
    @hookimpl
    def lfcs_register_extractors(self, registry):
        class NoExtract:
            def __init__(self, params):
                pass

        registry.register("lazy", NoExtract)


def test_a_wrong_shaped_component_is_caught_at_registration():
    regs = load_registries(get_plugin_manager(extra_plugins=[WrongShape()]))
    (name, reason), = regs.broken.items()
    assert "extractor 'lazy': NoExtract lacks extract() of the LineExtractor protocol" in reason
    assert "lazy" not in regs.extractors


class Future:
    lfcs_plugin_api = 99


def test_a_plugin_requiring_a_newer_api_is_refused_in_one_line():
    with pytest.raises(PluginError, match=r"requires lfcs plugin API 99, this lfcs 0.1.0 has 1"):
        get_plugin_manager(extra_plugins=[Future()])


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
        from lfcs.plugins.hookspecs import hookimpl

        @hookimpl
        def lfcs_register_scan_filters(registry):
            registry.register("median3", lambda params: None)
        """, version="2.1.0")
    result = run_cli("plugins", env=env)
    assert result.code == 0, result
    line = next(l for l in result.out.splitlines() if l.startswith("median "))
    assert "lfcs-median 2.1.0" in line and "scan filters: median3" in line


BROKEN_PLUGINS = {
    "import": "raise ImportError('needs libfoo')\n",
    "hook": """
        from lfcs.plugins.hookspecs import hookimpl

        @hookimpl
        def lfcs_register_matchers(registry):
            raise KeyError("no such index")
        """,
    "commands": """
        from lfcs.plugins.hookspecs import hookimpl

        @hookimpl
        def lfcs_register_commands(cli):
            raise ValueError("bad command")
        """,
    "collision": """
        from lfcs.plugins.hookspecs import hookimpl

        @hookimpl
        def lfcs_register_scan_filters(registry):
            from lfcs.scans.filters import RangeGate, RangeGateParams
            registry.register("range-gate", RangeGate, params=RangeGateParams)
        """,
    "shape": """
        from lfcs.plugins.hookspecs import hookimpl

        class NoPredict:
            def __init__(self, params):
                pass

        @hookimpl
        def lfcs_register_motion_models(registry):
            registry.register("teleport", NoPredict)
        """,
    "api": "lfcs_plugin_api = 2\n",
}
BROKEN_REASONS = {
    "import": "failed to load: ImportError: needs libfoo",
    "hook": "lfcs_register_matchers raised KeyError: 'no such index'",
    "commands": "lfcs_register_commands raised ValueError: bad command",
    "shape": "motion model 'teleport': NoPredict lacks predict() of the MotionModel protocol",
    "api": "requires lfcs plugin API 2, this lfcs 0.1.0 has 1",
}


@pytest.mark.parametrize("case", sorted(BROKEN_PLUGINS))
def test_cli_keeps_working_beside_a_broken_plugin(tmp_path, case):
    env = fake_distribution(tmp_path / "site", f"lfcs-{case}", BROKEN_PLUGINS[case])
    plan = ROOT / "maps" / "office-segments.json"
    for args in (["--help"], ["--version"], ["validate", plan],
                 ["convert", plan, "-o", tmp_path / "m.json"]):
        result = run_cli(*args, env=env)
        assert result.code == 0, (args, result)
        assert "Traceback" not in result.err
        if case in BROKEN_REASONS and args[0] in ("validate", "convert"):
            assert f"lfcs: warning: plugin '{case}' skipped: {BROKEN_REASONS[case]} " \
                   f"(block it with --block {case})" in result.err, result
    listing = run_cli("plugins", env=env)
    assert listing.code == 0, listing
    row = next(line for line in listing.out.splitlines() if line.startswith(f"{case} "))
    if case in BROKEN_REASONS:
        assert row.endswith(f"broken: {BROKEN_REASONS[case]}") and f"lfcs-{case} 9.9" in row
    assert "lfcs-scan-filters" in listing.out  # the healthy ones are listed
    blocked = run_cli("--block", case, "plugins", env=env)
    assert blocked.code == 0 and "warning" not in blocked.err, blocked


def test_a_collision_with_a_builtin_fails_only_a_run_that_uses_it(tmp_path):
    env = fake_distribution(tmp_path / "site", "lfcs-collision", BROKEN_PLUGINS["collision"])
    conv = run_cli("convert", ROOT / "maps" / "office.dxf", "--layer-config",
                   ROOT / "maps" / "office-layers.toml", "-o", tmp_path / "map.json", env=env)
    assert conv.code == 0, conv
    log = ROOT / "maps" / "office-walk.jsonl.gz"
    cfg = tmp_path / "cfg.toml"
    cfg.write_text("filters = []\n")
    ok = run_cli("run", "--map", tmp_path / "map.json", "--log", log, "--config", cfg,
                 "--out", tmp_path / "a.csv", "-q", env=env)
    assert ok.code == 0, ok
    used = run_cli("run", "--map", tmp_path / "map.json", "--log", log, "--out",
                   tmp_path / "b.csv", "-q", env=env)
    assert_user_error(used, "plugin 'collision': scan filter 'range-gate' is also registered "
                            "by 'lfcs-scan-filters'", "--block collision:range-gate")
    fixed = run_cli("run", "--map", tmp_path / "map.json", "--log", log, "--out",
                    tmp_path / "c.csv", "-q", "--block", "collision:range-gate", env=env)
    assert fixed.code == 0, fixed


def test_block_warns_about_names_that_match_nothing():
    result = run_cli("--block", "people", "plugins")
    assert result.code == 0
    assert "lfcs: warning: --block people: no plugin of that name" in result.err
    assert "a component is blocked as PLUGIN:COMPONENT" in result.err


def test_traceback_on_request(tmp_path):
    missing = tmp_path / "none.json"
    plain = run_cli("validate", missing)
    assert_user_error(plain, str(missing))
    deep = run_cli("--traceback", "validate", missing)
    assert deep.code == 2 and "Traceback" in deep.err and deep.err.rstrip().endswith(
        plain.err.strip())
    assert "Traceback" in run_cli("validate", missing, env={"LFCS_DEBUG": "1"}).err
