"""pytest fixtures for plugin authors, loaded automatically where lfcs is installed.

(lfcs registers this module in pytest's ``pytest11`` entry-point group.)
A plugin's tests use them without installing the plugin::

    def test_my_filter_runs_the_bundled_walk(lfcs_registries, lfcs_run):
        regs = lfcs_registries(my_plugin_module)          # built-ins + my plugin
        estimates, stats = lfcs_run("maps/map.json", "maps/office-walk.jsonl.gz",
                                    {"filters": [{"name": "my-filter"}]}, registries=regs)
        assert stats.lost_scans == 0
"""

from __future__ import annotations

import pytest

__all__ = ["lfcs_registries", "lfcs_run"]


@pytest.fixture
def lfcs_registries():
    """``lfcs_registries(*plugins, block=())`` -> :class:`~lfcs.plugins.manager.Registries`.

    The built-ins, every installed plugin, and ``plugins`` (modules, classes
    or objects with ``lfcs_register_*`` hooks) registered directly.
    """
    from lfcs.plugins.manager import get_plugin_manager, load_registries

    def make(*plugins, block=()):
        return load_registries(get_plugin_manager(block=block, extra_plugins=plugins))

    return make


@pytest.fixture
def lfcs_run(lfcs_registries):
    """``lfcs_run(map, log, config=None, *, registries=None, height=None, initial_pose=None)``.

    Localizes ``log`` (a path, read by the reader its suffix selects, or an
    iterable of events) against ``map`` (a :class:`~lfcs.linemap.LineMap` or a
    map JSON path) with ``config`` (a :class:`~lfcs.localization.config.PipelineConfig`,
    a dict of the config file's keys, a config file path, or ``None``);
    returns ``(list of Estimate, RunStats)``.
    """
    from pathlib import Path

    from lfcs.facade import localize
    from lfcs.io.maps.mapjson import read_map
    from lfcs.localization.config import PipelineConfig, load_config, open_log
    from lfcs.localization.pipeline import RunStats

    def run(linemap, log, config=None, *, registries=None, height=None, initial_pose=None):
        regs = registries or lfcs_registries()
        if isinstance(linemap, (str, Path)):
            linemap = read_map(linemap)
        if height is not None:
            linemap = linemap.at_height(height)
        if config is None or isinstance(config, dict):
            config = PipelineConfig.model_validate(config or {})
        elif isinstance(config, (str, Path)):
            config = load_config(config)
        if isinstance(log, (str, Path)):
            log = open_log(config, regs, log)
        stats = RunStats()
        estimates = list(localize(linemap, log, config, registries=regs,
                                  initial_pose=initial_pose, stats=stats))
        return estimates, stats

    return run
