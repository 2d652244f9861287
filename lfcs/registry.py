"""Registries of named, configurable components.

A registry maps a name to a factory and a pydantic parameter model; the
config loader validates each component's parameters against it
(``extra="forbid"``) and asks the factory for the component.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from pydantic import BaseModel, ConfigDict, ValidationError

from .errors import ConfigError, InputError, PluginError, UnknownComponentError

__all__ = ["NoParams", "ComponentSpec", "Registry", "format_validation_error"]


class NoParams(BaseModel):
    """Parameter model of a component that takes none."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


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


def format_validation_error(err: ValidationError, prefix: str = "") -> str:
    """One line naming the first bad location and value of a pydantic error."""
    first = err.errors()[0]
    loc = prefix
    for part in first.get("loc", ()):
        loc += f"[{part}]" if isinstance(part, int) else (f".{part}" if loc else str(part))
    value = first.get("input")
    shown = repr(value)
    if len(shown) > 60:
        shown = shown[:57] + "..."
    more = len(err.errors()) - 1
    tail = f" (and {more} more error{'s' * (more > 1)})" if more else ""
    where = f"{loc}: " if loc else ""
    return f"{where}{first['msg']} (got {shown}){tail}"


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

    def register(self, name: str, factory, *, params: type[BaseModel] = NoParams,
                 description: str = "", suffixes=()) -> None:
        """Add a component; a name registered twice is a :class:`PluginError`."""
        if name in self._specs:
            other = self._specs[name].plugin
            raise PluginError(self.current_plugin or "?",
                              f"{self.kind} {name!r} is already registered by {other!r}")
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

    def get(self, name: str, *, source=None) -> ComponentSpec:
        """The spec called ``name``, or :class:`UnknownComponentError`."""
        try:
            return self._specs[name]
        except KeyError:
            raise UnknownComponentError(self.kind, name, self._specs, source) from None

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
            return spec.factory(params)
        except (ConfigError, PluginError):
            raise
        except Exception as exc:  # a plugin's factory failed: name the culprit
            raise PluginError(spec.plugin or name,
                              f"{self.kind} {name!r} failed to start: {exc}") from exc
