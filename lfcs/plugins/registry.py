"""Registries of named, configurable components.

A registry maps a name to a factory and a pydantic parameter model; the
config loader validates each component's parameters against it
(``extra="forbid"``) and asks the factory for the component.

Policies:

* **contracts** -- a class factory must have the methods of its kind's
  Protocol (checked at registration), any factory's product is checked when
  created; a wrong-shaped component is a :class:`PluginError` naming the plugin;
* **collisions** -- a name registered by two plugins is kept by the first
  and is an error only when something asks for it (``get``/``create``);
  ``override=True`` replaces an earlier registration explicitly;
* **blocking** -- ``(plugin, component)`` pairs given as ``blocked`` are
  not registered (``--block plugin:component``).
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from pydantic import BaseModel, ValidationError

from lfcs.errors import ConfigError, InputError, PluginError, UnknownComponentError
from lfcs.models import StrictModel, format_validation_error

__all__ = ["NoParams", "ComponentSpec", "Registry"]


class NoParams(StrictModel):
    """Parameter model of a component that takes none."""


@dataclass(frozen=True)
class ComponentSpec:
    """One registered component.

    Attributes
    ----------
    name : str
    factory : callable
        ``factory(params) -> component``; ``params`` is an instance of
        ``params``.
    params : type[pydantic.BaseModel]
    description : str
    plugin : str
        The plugin that registered it.
    suffixes : tuple of str
        File suffixes handled (readers only).
    """

    name: str
    factory: Callable[[BaseModel], Any]
    params: type[BaseModel]
    description: str = ""
    plugin: str = ""
    suffixes: tuple = ()


@dataclass
class Registry:
    """Components of one kind, by name.

    Parameters
    ----------
    kind : str
        Human name of the kind, e.g. ``"extractor"`` (used in messages).
    """

    kind: str
    _specs: dict = field(default_factory=dict)
    current_plugin: str = ""
    protocol: type | None = None
    blocked: set = field(default_factory=set)
    conflicts: dict = field(default_factory=dict)
    blocked_seen: set = field(default_factory=set)

    def register(self, name: str, factory, *, params: type[BaseModel] = NoParams,
                 description: str = "", suffixes=(), override: bool = False) -> None:
        """Add a component.

        A name another plugin registered already is recorded as a collision
        (an error only when used) unless ``override=True``, which replaces it.
        A class ``factory`` missing a method of the kind's Protocol is a
        :class:`PluginError`.
        """
        plugin = self.current_plugin or "?"
        if (plugin, name) in self.blocked:
            self.blocked_seen.add((plugin, name))
            return
        self._check_class(name, factory)
        if name in self._specs and not override:
            if self._specs[name].plugin != plugin:
                self.conflicts.setdefault(name, [self._specs[name].plugin]).append(plugin)
                return
            raise PluginError(plugin, f"{self.kind} {name!r} is registered twice")
        if override:
            self.conflicts.pop(name, None)
        doc = description or (factory.__doc__ or "").strip().splitlines()[:1]
        doc = doc if isinstance(doc, str) else (doc[0] if doc else "")
        self._specs[name] = ComponentSpec(name, factory, params, doc, self.current_plugin,
                                          tuple(s.lower() for s in suffixes))

    def __contains__(self, name: str) -> bool:
        return name in self._specs

    def __iter__(self):
        return iter(self._specs.values())

    def __len__(self) -> int:
        return len(self._specs)

    def names(self) -> list[str]:
        """Registered names, sorted."""
        return sorted(self._specs)

    def drop_plugins(self, plugins) -> None:
        """Forget every component the named plugins registered (they are broken)."""
        for name in [n for n, spec in self._specs.items() if spec.plugin in plugins]:
            del self._specs[name]
        for name, owners in list(self.conflicts.items()):
            kept = [o for o in owners if o not in plugins]
            if len(kept) > 1:
                self.conflicts[name] = kept
            else:
                del self.conflicts[name]

    def get(self, name: str, *, source=None) -> ComponentSpec:
        """The spec called ``name``, or :class:`UnknownComponentError`.

        A name two plugins registered is a :class:`PluginError` naming both.
        """
        if name in self.conflicts:
            first, *others = self.conflicts[name]
            raise PluginError(others[0], f"{self.kind} {name!r} is also registered by "
                                         f"{first!r}; block one (--block {others[0]}:{name} "
                                         f"or --block {first}:{name}) or register it with "
                                         f"override=True")
        try:
            return self._specs[name]
        except KeyError:
            raise UnknownComponentError(self.kind, name, self._specs, source) from None

    def _methods(self) -> list[str]:
        if self.protocol is None:
            return []
        return [n for n, v in vars(self.protocol).items()
                if not n.startswith("_") and callable(v)]

    def _check_class(self, name: str, factory) -> None:
        if not inspect.isclass(factory):
            return
        missing = [m for m in self._methods() if not callable(getattr(factory, m, None))]
        if missing:
            raise PluginError(self.current_plugin or "?",
                              f"{self.kind} {name!r}: {factory.__name__} lacks "
                              f"{', '.join(missing)}() of the {self.protocol.__name__} protocol")

    def _check_product(self, spec: ComponentSpec, obj) -> None:
        missing = [m for m in self._methods() if not callable(getattr(obj, m, None))]
        if missing:
            raise PluginError(spec.plugin or spec.name,
                              f"{self.kind} {spec.name!r}: its factory returned "
                              f"{type(obj).__name__}, which lacks {', '.join(missing)}() of the "
                              f"{self.protocol.__name__} protocol")

    def for_suffix(self, path) -> ComponentSpec | None:
        """The first component whose suffixes end ``path`` (case-insensitive)."""
        lower = str(path).lower()
        matches = [s for s in self._specs.values() if any(lower.endswith(x) for x in s.suffixes)]
        return max(matches, key=lambda s: max(len(x) for x in s.suffixes), default=None)

    def for_file(self, path, name: str | None = None, *, hint: str = "") -> ComponentSpec:
        """The component for ``path``: ``name`` if given, else by suffix.

        A directory is matched by its ``metadata.yaml`` (a ROS 2 bag).  No
        match is an :class:`InputError` naming the file and the known suffixes
        (``hint`` says how to choose one).
        """
        if name:
            return self.get(name)
        target = Path(path)
        spec = self.for_suffix(target / "metadata.yaml" if target.is_dir() else target)
        if spec is None:
            known = ", ".join(sorted({s for spec in self for s in spec.suffixes})) or "none"
            raise InputError(path, f"no {self.kind} for this file name (known suffixes: "
                                   f"{known}){'; ' + hint if hint else ''}")
        return spec

    def parse_params(self, name: str, params: dict | None = None, *, source=None,
                     where: str = "") -> BaseModel:
        """Validate ``params`` against the component's model (``ConfigError`` if bad)."""
        spec = self.get(name, source=source)
        try:
            return spec.params.model_validate(params or {})
        except ValidationError as err:
            raise ConfigError(source, format_validation_error(err, where or name)) from None

    def create(self, name: str, params: dict | BaseModel | None = None, *, source=None,
               where: str = ""):
        """Instantiate component ``name`` with validated ``params``."""
        spec = self.get(name, source=source)
        if not isinstance(params, BaseModel):
            params = self.parse_params(name, params, source=source, where=where)
        try:
            obj = spec.factory(params)
        except PluginError:
            raise
        except ConfigError as exc:  # name the config, the component and the plugin
            if exc.path is not None:
                raise
            raise ConfigError(source, f"{where or name}: {exc.problem} ({self.kind} {name!r} "
                                      f"of plugin {spec.plugin!r})") from exc
        except Exception as exc:  # a plugin's factory failed: name the culprit
            raise PluginError(spec.plugin or name, f"{self.kind} {name!r} raised "
                                                   f"{type(exc).__name__}: {exc} while "
                                                   f"starting") from exc
        self._check_product(spec, obj)
        return obj
