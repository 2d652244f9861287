"""Hook specifications: every extension point of lfcs, in one module.

Each hook receives a :class:`~lfcs.plugins.registry.Registry` (or the CLI group) and
registers components into it; the built-in plugins in :mod:`lfcs.plugins.builtins`
implement exactly these hooks (registered on the manager directly, as pytest
registers its own), third-party ones are found through the ``lfcs``
entry-point group.  Component contracts are in :mod:`lfcs.components`.

A plugin module (or object) may declare the plugin API it was written for as
``lfcs_plugin_api = 1``; one asking for a newer API than :data:`PLUGIN_API`
is skipped with a one-line reason instead of failing mid-run.

Example
-------
>>> from lfcs.plugins.hookspecs import hookimpl
>>> @hookimpl
... def lfcs_register_extractors(registry):
...     registry.register("ransac", make_ransac, params=RansacParams)
"""

from __future__ import annotations

import pluggy

__all__ = ["PROJECT", "PLUGIN_API", "hookspec", "hookimpl"]

PROJECT = "lfcs"

#: The plugin API this lfcs provides (hook names and signatures, component
#: Protocols, registry calls); raised when any of them changes incompatibly.
PLUGIN_API = 1
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def lfcs_register_plan_readers(registry) -> None:
    """Register floor-plan readers.

    A reader is a :class:`~lfcs.components.PlanReader`: ``read(path, options)``
    returns a :class:`~lfcs.mapping.plan.Plan` in metres.  Register with
    ``registry.register(name, factory, params=Model, suffixes=(".dxf",))``.
    """


@hookspec
def lfcs_register_log_readers(registry) -> None:
    """Register log readers (CARMEN, bags, ...).

    A reader is a :class:`~lfcs.components.LogReader`: ``read(path)`` yields
    :class:`~lfcs.scans.scan.OdometryEvent` and :class:`~lfcs.scans.scan.ScanEvent` in
    time order, streamed.  Register with ``suffixes=`` for auto-detection.
    """


@hookspec
def lfcs_register_scan_filters(registry) -> None:
    """Register scan filters (:class:`~lfcs.components.ScanFilter`)."""


@hookspec
def lfcs_register_extractors(registry) -> None:
    """Register line extractors (:class:`~lfcs.components.LineExtractor`)."""


@hookspec
def lfcs_register_matchers(registry) -> None:
    """Register data-association matchers (:class:`~lfcs.components.Matcher`)."""


@hookspec
def lfcs_register_gates(registry) -> None:
    """Register observation gates (:class:`~lfcs.components.ObservationGate`)."""


@hookspec
def lfcs_register_motion_models(registry) -> None:
    """Register motion models (:class:`~lfcs.components.MotionModel`)."""


@hookspec
def lfcs_register_commands(cli) -> None:
    """Add commands to the ``lfcs`` CLI.

    Parameters
    ----------
    cli : click.Group
        The root group; call ``cli.add_command(command)``.
    """
