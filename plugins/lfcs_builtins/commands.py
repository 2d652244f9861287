"""Built-in plugin: the ``lfcs`` CLI commands (one module each under ``lfcs.cli``)."""

from __future__ import annotations

import importlib

from lfcs.hookspecs import hookimpl

#: Modules of :mod:`lfcs.cli` that define a ``command``.
COMMAND_MODULES = (
    "schema",
    "extract",
    "unevenness",
    "paper",
    "plugins",
    "convert",
    "render",
    "validate",
    "export_grid",
    "run",
    "audit",
    "build_map",
    "evaluate",
    "fit_motion",
)


@hookimpl
def lfcs_register_commands(cli):
    for name in COMMAND_MODULES:
        cli.add_command(importlib.import_module(f"lfcs.cli.{name}").command)
