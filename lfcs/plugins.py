"""The plugin manager: a fresh one per call, no import-time global state.

The built-in plugins (:data:`lfcs.builtins.BUILTIN_PLUGINS`) are registered
on the manager directly, as pytest registers its own; third-party plugins
are found through the ``lfcs`` entry-point group.  ``LFCS_BLOCK_PLUGINS``
(comma-separated names) or ``block=`` keeps named plugins out.
:func:`load_registries` calls every ``register`` hook, one plugin at a time
so each component knows who registered it.
"""

from __future__ import annotations

import importlib
import os
from dataclasses import dataclass, fields

import pluggy

from lfcs import __version__, hookspecs
from lfcs.builtins import BUILTIN_PLUGINS
from lfcs.errors import PluginError
from lfcs.registry import Registry

__all__ = ["Registries", "get_plugin_manager", "load_registries", "plugin_versions",
           "BLOCK_ENV"]

BLOCK_ENV = "LFCS_BLOCK_PLUGINS"


@dataclass
class Registries:
    """Every registry, one per extension point."""

    plan_readers: Registry
    log_readers: Registry
    scan_filters: Registry
    extractors: Registry
    matchers: Registry
    gates: Registry
    motion_models: Registry

    @classmethod
    def new(cls) -> "Registries":
        kinds = {"plan_readers": "plan reader", "log_readers": "log reader",
                 "scan_filters": "scan filter", "extractors": "extractor",
                 "matchers": "matcher", "gates": "gate", "motion_models": "motion model"}
        return cls(**{k: Registry(v) for k, v in kinds.items()})

    def items(self):
        """``(hook suffix, registry)`` pairs."""
        return [(f.name, getattr(self, f.name)) for f in fields(self)]


def _blocked(block) -> list[str]:
    names = list(block or ())
    names += [n.strip() for n in os.environ.get(BLOCK_ENV, "").split(",") if n.strip()]
    return names


def get_plugin_manager(block=(), extra_plugins=()) -> pluggy.PluginManager:
    """A new plugin manager with the built-ins and the ``lfcs`` entry points loaded.

    Parameters
    ----------
    block : iterable of str
        Plugin (entry-point) names not to load.
    extra_plugins : iterable
        Objects or modules to register directly (tests, embedding).
    """
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    for name in _blocked(block):
        pm.set_blocked(name)
    for name, module in BUILTIN_PLUGINS.items():
        if not pm.is_blocked(name):
            pm.register(importlib.import_module(module), name=name)
    try:
        pm.load_setuptools_entrypoints(hookspecs.PROJECT)
    except Exception as exc:  # a broken third-party plugin must not crash lfcs silently
        raise PluginError(_first_unloaded(pm), f"failed to load: {exc!r}") from exc
    for plugin in extra_plugins:
        pm.register(plugin)
    return pm


def _first_unloaded(pm) -> str:
    """The entry point pluggy was loading when it failed (same order as pluggy)."""
    import importlib.metadata

    for dist in importlib.metadata.distributions():
        for ep in dist.entry_points:
            if ep.group == hookspecs.PROJECT and not (pm.get_plugin(ep.name) or pm.is_blocked(ep.name)):
                return ep.name
    return "?"


def load_registries(pm: pluggy.PluginManager | None = None, **kwargs) -> Registries:
    """Call every ``lfcs_register_*`` hook into fresh registries."""
    pm = pm or get_plugin_manager(**kwargs)
    regs = Registries.new()
    for suffix, registry in regs.items():
        caller = getattr(pm.hook, f"lfcs_register_{suffix}")
        for impl in reversed(caller.get_hookimpls()):
            registry.current_plugin = impl.plugin_name
            try:
                impl.function(registry=registry)
            except PluginError:
                raise
            except Exception as exc:
                raise PluginError(impl.plugin_name, f"lfcs_register_{suffix} raised {exc!r}") from exc
        registry.current_plugin = ""
    return regs


def plugin_versions(pm: pluggy.PluginManager) -> dict[str, str]:
    """Plugin name -> version of the distribution that provides it."""
    out = {name: (f"lfcs {__version__}" if name in BUILTIN_PLUGINS else "")
           for name, _ in pm.list_name_plugin()}
    for plugin, dist in pm.list_plugin_distinfo():
        out[pm.get_name(plugin)] = f"{dist.project_name} {dist.version}"
    return out
