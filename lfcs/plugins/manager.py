"""The plugin manager: a fresh one per call, no import-time global state.

The built-in plugins (:data:`lfcs.plugins.builtins.BUILTIN_PLUGINS`) are registered
on the manager directly, as pytest registers its own; third-party plugins
are found through the ``lfcs`` entry-point group.  ``LFCS_BLOCK_PLUGINS``
(comma-separated) or ``block=`` keeps plugins out by name, or single
components as ``plugin:component``.

Isolation: a third-party plugin that fails to import, requires a newer
plugin API (:data:`lfcs.plugins.hookspecs.PLUGIN_API`), or whose ``register`` hook
raises is **skipped** and recorded in ``broken`` (plugin name -> reason):
``lfcs plugins`` lists it, the other commands print one warning line, and
every other plugin keeps working.  :func:`load_registries` calls every
``register`` hook one plugin at a time, so each component knows who
registered it.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import os
from dataclasses import dataclass, field, fields

import pluggy

from lfcs import __version__, components
from lfcs.plugins.builtins import BUILTIN_PLUGINS
from lfcs.errors import PluginError
from lfcs.plugins import hookspecs
from lfcs.plugins.registry import Registry

__all__ = ["Registries", "LfcsPluginManager", "get_plugin_manager", "load_registries",
           "plugin_versions", "split_blocks", "BLOCK_ENV"]

BLOCK_ENV = "LFCS_BLOCK_PLUGINS"

#: Registry attribute -> (kind, the Protocol its components honour).
KINDS = {
    "plan_readers": ("plan reader", components.PlanReader),
    "log_readers": ("log reader", components.LogReader),
    "scan_filters": ("scan filter", components.ScanFilter),
    "extractors": ("extractor", components.LineExtractor),
    "matchers": ("matcher", components.Matcher),
    "gates": ("gate", components.ObservationGate),
    "motion_models": ("motion model", components.MotionModel),
}


@dataclass
class Registries:
    """Every registry, one per extension point.

    Attributes
    ----------
    plan_readers, log_readers, scan_filters, extractors, matchers, gates, motion_models : Registry
    broken : dict of str to str
        Plugins skipped because a ``register`` hook raised (name -> reason),
        besides those the manager skipped at load (``pm.broken``).
    """

    plan_readers: Registry
    log_readers: Registry
    scan_filters: Registry
    extractors: Registry
    matchers: Registry
    gates: Registry
    motion_models: Registry
    broken: dict = field(default_factory=dict)

    @classmethod
    def new(cls, blocked_components=()) -> "Registries":
        """Empty registries; ``blocked_components``: ``(plugin, component)`` pairs to drop."""
        blocked = set(blocked_components)
        return cls(**{attr: Registry(kind, protocol=proto, blocked=blocked)
                      for attr, (kind, proto) in KINDS.items()})

    def items(self):
        """``(hook suffix, registry)`` pairs."""
        return [(f.name, getattr(self, f.name)) for f in fields(self) if f.name != "broken"]


class LfcsPluginManager(pluggy.PluginManager):
    """A pluggy manager that also remembers what it skipped and who provides what.

    Attributes
    ----------
    broken : dict of str to str
        Plugin name -> one-line reason it was skipped.
    distributions : dict of str to str
        Plugin name -> ``"distribution version"``.
    blocked_components : set of (str, str)
        ``(plugin, component)`` pairs blocked with ``--block plugin:component``.
    """

    def __init__(self):
        super().__init__(hookspecs.PROJECT)
        self.add_hookspecs(hookspecs)
        self.broken: dict[str, str] = {}
        self.distributions: dict[str, str] = {}
        self.blocked_components: set[tuple[str, str]] = set()


def split_blocks(block=()) -> tuple[list[str], set[tuple[str, str]]]:
    """Plugin names and ``(plugin, component)`` pairs from ``block`` and the environment."""
    names = [n for n in (block or ()) if n.strip(" :")]
    names += [n.strip() for n in os.environ.get(BLOCK_ENV, "").split(",") if n.strip()]
    plugins = [n for n in names if ":" not in n]
    pairs = {tuple(n.split(":", 1)) for n in names if ":" in n}
    return plugins, pairs


def _api_problem(plugin) -> str | None:
    wanted = getattr(plugin, "lfcs_plugin_api", hookspecs.PLUGIN_API)
    if not isinstance(wanted, int) or wanted > hookspecs.PLUGIN_API:
        return (f"requires lfcs plugin API {wanted!r}, this lfcs {__version__} has "
                f"{hookspecs.PLUGIN_API}")
    return None


def _load_entry_points(pm: LfcsPluginManager) -> None:
    seen = set()
    for dist in importlib.metadata.distributions():
        for ep in dist.entry_points:
            if ep.group != hookspecs.PROJECT or ep.name in seen:
                continue
            seen.add(ep.name)
            pm.distributions[ep.name] = f"{dist.metadata['Name']} {dist.version}"
            if pm.is_blocked(ep.name) or pm.has_plugin(ep.name):
                continue
            try:
                plugin = ep.load()
                problem = _api_problem(plugin)
                if problem is None:
                    pm.register(plugin, name=ep.name)
            except Exception as exc:  # isolation: a broken plugin is skipped, not fatal
                problem = f"failed to load: {type(exc).__name__}: {exc}"
            if problem:
                pm.broken[ep.name] = " ".join(problem.split())


def get_plugin_manager(block=(), extra_plugins=()) -> LfcsPluginManager:
    """A new plugin manager with the built-ins and the ``lfcs`` entry points loaded.

    Parameters
    ----------
    block : iterable of str
        Plugin names (or ``plugin:component``) not to load.
    extra_plugins : iterable
        Objects or modules to register directly (tests, embedding), named by
        their ``__name__`` (a module, a class) or their class's; a plugin
        requiring a newer plugin API is a :class:`PluginError`.
    """
    pm = LfcsPluginManager()
    names, pm.blocked_components = split_blocks(block)
    for name in names:
        pm.set_blocked(name)
    for name, module in BUILTIN_PLUGINS.items():
        pm.distributions[name] = f"lfcs {__version__}"
        if not pm.is_blocked(name):
            pm.register(importlib.import_module(module), name=name)
    _load_entry_points(pm)
    for plugin in extra_plugins:
        if pm.is_registered(plugin):  # installed too: its entry point loaded the same object
            continue
        problem = _api_problem(plugin)
        if problem:
            raise PluginError(getattr(plugin, "__name__", repr(plugin)), problem)
        name = getattr(plugin, "__name__", None) or type(plugin).__name__
        pm.register(plugin, name=None if pm.has_plugin(name) else name)
    return pm


def load_registries(pm: pluggy.PluginManager | None = None, **kwargs) -> Registries:
    """Call every ``lfcs_register_*`` hook into fresh registries.

    A hook that raises marks its plugin broken (``Registries.broken``) and
    removes everything that plugin registered; the others are unaffected.
    """
    pm = pm or get_plugin_manager(**kwargs)
    regs = Registries.new(getattr(pm, "blocked_components", ()))
    for suffix, registry in regs.items():
        caller = getattr(pm.hook, f"lfcs_register_{suffix}")
        for impl in caller.get_hookimpls():  # registration order: the built-ins first
            if impl.plugin_name in regs.broken:
                continue
            registry.current_plugin = impl.plugin_name
            try:
                impl.function(registry=registry)
            except PluginError as exc:  # a contract the registry checked
                regs.broken[impl.plugin_name] = exc.problem
            except Exception as exc:
                regs.broken[impl.plugin_name] = (f"lfcs_register_{suffix} raised "
                                                 f"{type(exc).__name__}: {exc}")
        registry.current_plugin = ""
    for _, registry in regs.items():
        registry.drop_plugins(regs.broken)
    return regs


def plugin_versions(pm: pluggy.PluginManager) -> dict[str, str]:
    """Plugin name -> version of the distribution that provides it."""
    known = getattr(pm, "distributions", {})
    return {name: known.get(name, "") for name, _ in pm.list_name_plugin()}
