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
        ctx.obj = CliState(get_plugin_manager(block=(*block, *blocked)) if blocked else pm)

    for impl in reversed(pm.hook.lfcs_register_commands.get_hookimpls()):
        try:
            impl.function(cli=cli)
        except Exception as exc:  # name the plugin, no traceback
            raise PluginError(impl.plugin_name, f"lfcs_register_commands raised {exc!r}") from exc
    return cli


def main(argv=None) -> None:
    """Run the CLI; exit 0 on success, 2 on bad input, 1 when a check fails."""
    try:
        cli = build_cli()
        code = cli.main(args=argv, prog_name="lfcs", standalone_mode=False)
    except click.exceptions.Exit as exc:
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
    sys.exit(code if isinstance(code, int) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()
