"""The lfcs error hierarchy.

Every error a user can cause derives from :class:`LfcsError`; the CLI turns
it into a one-line message and exit status 2, never a traceback.

* :class:`InputError` -- a file (plan, map, log, config) is unreadable or
  invalid.  It names the file and the problem.
* :class:`ConfigError` -- a configuration value is invalid (also an input
  error, kept apart so plugin authors can raise it from parameter checks).
* :class:`UnknownComponentError` -- a component name is not registered; the
  message lists the available ones and suggests the closest.
* :class:`PluginError` -- a plugin raised while being loaded or called.
* :class:`GeometryError` -- degenerate geometry under a ``"raise"`` policy.
"""

from __future__ import annotations

import difflib
from os import PathLike

__all__ = [
    "LfcsError",
    "InputError",
    "ConfigError",
    "UnknownComponentError",
    "PluginError",
    "GeometryError",
]


class LfcsError(Exception):
    """Base class of all errors raised on purpose by lfcs.

    Errors pickle with their message and attributes (not through ``__init__``),
    so one raised in a worker process or on a Dask worker (:mod:`lfcs.parallel`)
    is raised again, unchanged, in the caller.
    """

    exit_code = 2

    def __reduce__(self):
        return _rebuild, (type(self), self.args, self.__dict__)


def _rebuild(cls, args, state):
    """Unpickle an :class:`LfcsError` without calling its ``__init__``."""
    err = cls.__new__(cls)
    Exception.__init__(err, *args)
    err.__dict__.update(state)
    return err


class InputError(LfcsError):
    """An input file is unreadable or invalid.

    Parameters
    ----------
    path : str or PathLike or None
        The offending file (``None`` for in-memory input).
    problem : str
        What is wrong, one line, without the file name.
    """

    def __init__(self, path: str | PathLike[str] | None, problem: str):
        self.path = None if path is None else str(path)
        self.problem = " ".join(str(problem).split())
        super().__init__(f"{self.path}: {self.problem}" if self.path else self.problem)


class ConfigError(InputError):
    """A configuration value is invalid."""


class UnknownComponentError(ConfigError):
    """A component name is not in its registry.

    Parameters
    ----------
    kind : str
        The registry's kind, e.g. ``"extractor"``.
    name : str
        The name asked for.
    available : iterable of str
        The registered names.
    path : str, optional
        The config file that asked for it.
    """

    def __init__(self, kind: str, name: str, available, path=None):
        self.kind, self.name = kind, name
        self.available = sorted(available)
        close = difflib.get_close_matches(name, self.available, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        listed = ", ".join(self.available) or "none"
        super().__init__(path, f"unknown {kind} {name!r} (available: {listed}){hint}")


class PluginError(LfcsError):
    """A plugin failed while being loaded or called.

    Parameters
    ----------
    plugin : str
        The plugin (or component) name.
    problem : str
        What happened.
    """

    def __init__(self, plugin: str, problem: str):
        self.plugin = plugin
        self.problem = " ".join(str(problem).split())
        super().__init__(f"plugin {plugin!r}: {self.problem}")


class GeometryError(LfcsError, ValueError):
    """Degenerate geometry met with ``on_degenerate="raise"``."""
