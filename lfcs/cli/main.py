"""Entry point of the ``lfcs`` command.

The built-in commands (one module each in :mod:`lfcs.cli`, listed in
:data:`COMMAND_MODULES`) are added directly, so they exist whatever is
blocked or broken; plugins add theirs through the ``lfcs_register_commands``
hook, with a fresh plugin manager per call.  A broken plugin is skipped with
one warning line.  User errors (:class:`~lfcs.errors.LfcsError`) print one
line and exit 2 (``--traceback`` or ``LFCS_DEBUG=1``: the traceback first).
"""

from __future__ import annotations

import importlib
import os
import sys
import traceback
import warnings

import click

from lfcs import __version__
from lfcs.cli.options import ARGV_KEY, CliState
from lfcs.errors import LfcsError

__all__ = ["COMMAND_MODULES", "build_cli", "main"]

#: Modules of :mod:`lfcs.cli` that define a built-in ``command``.
COMMAND_MODULES = ("schema", "extract", "unevenness", "paper", "plugins", "plugin", "convert",
                   "render", "validate", "export_grid", "run", "audit", "build_map", "evaluate",
                   "fit_motion", "simulate", "signoff", "report", "layers", "ros2")


def _warn(message: str) -> None:
    """One ``lfcs: warning:`` line, printed by :func:`main` after the command succeeds."""
    warnings.warn(message, stacklevel=2)


def _block_option(command: click.Command) -> None:
    """Give ``command`` (and the subcommands of a group) a ``--block`` option.

    The values are read from the whole argument list before the CLI is built
    (:func:`_pre_parse`); the option only makes the word legal everywhere.
    """
    if not any("--block" in getattr(param, "opts", ()) for param in command.params):
        command.params.append(click.Option(
            ["--block"], multiple=True, metavar="NAME", expose_value=False,
            help="Do not load this plugin, or PLUGIN:COMPONENT (repeatable; also "
                 "LFCS_BLOCK_PLUGINS=a,b)."))
    for sub in getattr(command, "commands", {}).values():
        _block_option(sub)


def _plugin_commands(pm, cli) -> None:
    """Each plugin's commands; a hook that raises marks the plugin broken, the rest stay."""
    for impl in reversed(pm.hook.lfcs_register_commands.get_hookimpls()):
        scratch = click.Group("scratch")
        try:
            impl.function(cli=scratch)
        except Exception as exc:
            pm.broken[impl.plugin_name] = (f"lfcs_register_commands raised "
                                           f"{type(exc).__name__}: {exc}")
            continue
        for command in scratch.commands.values():
            cli.add_command(command)


def _check_blocks(pm, block) -> None:
    """Warn about ``--block`` names that match no plugin."""
    from lfcs.plugins.manager import split_blocks

    known = set(pm.distributions) | {n for n, plugin in pm.list_name_plugin() if plugin is not None}
    names, pairs = split_blocks(block)
    for name in names:
        if name not in known:
            _warn(f"--block {name}: no plugin of that name (plugins: "
                  f"{', '.join(sorted(known))}; a component is blocked as PLUGIN:COMPONENT)")
    for plugin, component in sorted(pairs):
        if plugin not in known:
            _warn(f"--block {plugin}:{component}: no plugin {plugin!r}")


class _Root(click.Group):
    """The root group; it records its arguments for the reports' ``command`` field."""

    def parse_args(self, ctx, args):
        ctx.meta[ARGV_KEY] = list(args)
        return super().parse_args(ctx, args)


def build_cli(block=()) -> click.Group:
    """The root group with the built-in commands and every plugin's commands."""
    from lfcs.plugins.manager import get_plugin_manager

    pm = get_plugin_manager(block=block)

    @click.group(cls=_Root, context_settings={"help_option_names": ["-h", "--help"]})
    @click.version_option(__version__, prog_name="lfcs")
    @click.option("--block", "blocked", multiple=True, metavar="NAME",
                  help="Do not load this plugin, or PLUGIN:COMPONENT (repeatable, on any "
                       "command; also LFCS_BLOCK_PLUGINS=a,b).")
    @click.option("--traceback", is_flag=True,
                  help="On an error, print the full traceback too (also LFCS_DEBUG=1).")
    @click.pass_context
    def cli(ctx, blocked, traceback):
        """lfcs: floor plans to oriented line maps, EKF line localization and
        observability audits for robots with a 2D laser (LFCS)."""
        listing = ctx.invoked_subcommand == "plugins"
        ctx.obj = CliState(pm, warn=None if listing else _warn)
        _announce_compile(ctx.invoked_subcommand)
        _check_blocks(pm, block)
        if not listing:
            for name, reason in sorted(pm.broken.items()):
                _warn(f"plugin {name!r} skipped: {reason} (block it with --block {name})")

    for name in COMMAND_MODULES:
        cli.add_command(importlib.import_module(f"lfcs.cli.{name}").command)
    _plugin_commands(pm, cli)
    for command in cli.commands.values():
        _block_option(command)
    return cli


#: the commands whose first run compiles numba kernels
KERNEL_COMMANDS = {"run", "extract", "unevenness", "simulate", "signoff", "build-map",
                   "fit-motion", "paper", "ros2"}


def _announce_compile(command: str | None) -> None:
    """Say so before a first run spends a minute compiling (nothing once cached)."""
    from lfcs import kernels

    jit = os.environ.get("NUMBA_DISABLE_JIT", "0") in ("", "0")
    if command in KERNEL_COMMANDS and jit and kernels.is_cold():
        click.echo(f"lfcs: compiling kernels (once, about {kernels.COMPILE_SECONDS} s of CPU; "
                   "cached afterwards)", err=True)


def _pre_parse(args) -> tuple[list[str], bool]:
    """Every ``--block NAME`` (anywhere before ``--``) and whether to show tracebacks."""
    names, debug, i = [], os.environ.get("LFCS_DEBUG", "") not in ("", "0"), 0
    while i < len(args) and args[i] != "--":
        if args[i] == "--block" and i + 1 < len(args):
            names.append(args[i + 1])
            i += 1
        elif args[i].startswith("--block="):
            names.append(args[i].partition("=")[2])
        elif args[i] == "--traceback":
            debug = True
        i += 1
    return names, debug


def main(argv=None) -> None:
    """Run the CLI; exit 0 on success, 2 on bad input, 1 when a check fails.

    Python and numpy warnings raised by a command are held back: after a
    failure the one error line is all that is printed; after a success each
    distinct warning follows as one ``lfcs: warning:`` line.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code = _run(argv)
    if code in (0, 1):
        for text in dict.fromkeys(" ".join(str(w.message).split()) for w in caught):
            click.echo(f"lfcs: warning: {text}", err=True)
    sys.exit(code)


def _run(argv) -> int:
    """The command's exit status; every user error printed as one line."""
    args = sys.argv[1:] if argv is None else list(argv)
    block, debug = _pre_parse(args)
    try:
        cli = build_cli(block=block)
        code = cli.main(args=args, prog_name="lfcs", standalone_mode=False)
    except click.exceptions.Exit as exc:
        code = exc.exit_code
    except click.UsageError as exc:  # one line, like every other bad input
        where = exc.ctx.command_path if exc.ctx is not None else "lfcs"
        message = " ".join(exc.format_message().split())
        click.echo(f"lfcs: error: {where}: {message} (see '{where} --help')", err=True)
        code = exc.exit_code
    except click.ClickException as exc:
        exc.show()
        code = exc.exit_code
    except click.Abort:
        click.echo("lfcs: aborted", err=True)
        code = 130
    except LfcsError as exc:
        if debug:
            traceback.print_exception(exc)
        click.echo(f"lfcs: error: {exc}", err=True)
        code = exc.exit_code
    except KeyboardInterrupt:
        click.echo("lfcs: interrupted", err=True)
        code = 130
    except OSError as exc:  # the disk, not lfcs: full, read-only, permissions
        where = exc.filename or "lfcs"
        click.echo(f"lfcs: error: {where}: {exc.strerror or exc}", err=True)
        code = 2
    except (Exception, RecursionError) as exc:  # a bug: still one line, no traceback
        if debug:
            raise
        message = " ".join(str(exc).split())[:300]
        click.echo(f"lfcs: internal error: {type(exc).__name__}: {message} (a bug; rerun "
                   "with LFCS_DEBUG=1 for the traceback and please report it)", err=True)
        code = 70
    return code if isinstance(code, int) else 0


if __name__ == "__main__":  # pragma: no cover
    main()
