"""Entry point of the ``lfcs`` command.

Commands are added through the ``lfcs_register_commands`` hook (the built-in
ones by ``lfcs_builtins.commands``), with a fresh plugin manager per call.
User errors (:class:`~lfcs.errors.LfcsError`) print one line and exit 2.
"""

from __future__ import annotations

import sys

import click

from .. import __version__
from ..errors import LfcsError, PluginError
from .options import CliState

__all__ = ["build_cli", "main"]


def build_cli(block=()) -> click.Group:
    """The root group with every plugin's commands registered."""
    from ..plugins import get_plugin_manager

    pm = get_plugin_manager(block=block)

    @click.group(context_settings={"help_option_names": ["-h", "--help"]})
    @click.version_option(__version__, prog_name="lfcs")
    @click.option("--block", "blocked", multiple=True, metavar="NAME",
                  help="Do not load this plugin's components (repeatable; also "
                       "LFCS_BLOCK_PLUGINS=a,b).")
    @click.pass_context
    def cli(ctx, blocked):
        """lfcs: floor plans to oriented line maps, EKF line localization and
        observability audits for robots with a 2D laser (LFCS)."""
        extra = set(blocked) - set(block)  # main() already built pm without them
        ctx.obj = CliState(get_plugin_manager(block=(*block, *extra)) if extra else pm)

    for impl in reversed(pm.hook.lfcs_register_commands.get_hookimpls()):
        try:
            impl.function(cli=cli)
        except Exception as exc:  # name the plugin, no traceback
            raise PluginError(impl.plugin_name, f"lfcs_register_commands raised {exc!r} "
                                                f"(block it with --block {impl.plugin_name})") from exc
    return cli


def _root_blocks(args) -> list[str]:
    """The ``--block NAME`` values given before the command (they also drop its commands)."""
    names, i = [], 0
    while i < len(args) and args[i].startswith("-"):
        if args[i] == "--block" and i + 1 < len(args):
            names.append(args[i + 1])
            i += 1
        elif args[i].startswith("--block="):
            names.append(args[i].partition("=")[2])
        i += 1
    return names


def main(argv=None) -> None:
    """Run the CLI; exit 0 on success, 2 on bad input, 1 when a check fails.

    Python and numpy warnings raised by a command are held back: after a
    failure the one error line is all that is printed; after a success each
    distinct warning follows as one ``lfcs: warning:`` line.
    """
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code = _run(argv)
    if code in (0, 1):
        for text in dict.fromkeys(" ".join(str(w.message).split()) for w in caught):
            click.echo(f"lfcs: warning: {text}", err=True)
    sys.exit(code)


def _run(argv) -> int:
    """The command's exit status; every user error printed as one line."""
    try:
        args = sys.argv[1:] if argv is None else list(argv)
        cli = build_cli(block=_root_blocks(args))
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
        import os

        if os.environ.get("LFCS_DEBUG"):
            raise
        message = " ".join(str(exc).split())[:300]
        click.echo(f"lfcs: internal error: {type(exc).__name__}: {message} (a bug; rerun "
                   "with LFCS_DEBUG=1 for the traceback and please report it)", err=True)
        code = 70
    return code if isinstance(code, int) else 0


if __name__ == "__main__":  # pragma: no cover
    main()
