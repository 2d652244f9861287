"""``lfcs plugin new``: a ready plugin distribution to start from.

``lfcs plugin new NAME --kind KIND [-o DIR]`` writes ``lfcs-NAME/`` (the
pyproject with the ``lfcs`` entry point, the component with typed parameters
and its registering hook, a test using the conformance kit and the
``lfcs_registries`` / ``lfcs_run`` fixtures, a README).  It installs and passes
its own tests unchanged.  The target folder must not exist; it is written
in a temporary folder beside it and renamed, so a failure leaves nothing.
"""

from __future__ import annotations

import re
import shutil
import tempfile
from pathlib import Path

import click

from lfcs import __version__
from lfcs.errors import InputError

__all__ = ["command"]

NAME = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")


@click.group("plugin")
def command():
    """Plugin authoring: start a new plugin distribution."""


@command.command("new")
@click.argument("name")
@click.option("--kind", required=True, type=click.Choice(
    ["extractor", "matcher", "filter", "gate", "motion", "reader", "command"]),
    help="The extension point the component plugs into.")
@click.option("-o", "--output", "parent", type=click.Path(file_okay=False, path_type=Path),
              default=Path("."), show_default=True, help="Folder to create lfcs-NAME/ in.")
def new(name: str, kind: str, parent: Path):
    """Write lfcs-NAME/: a plugin distribution with one KIND component called NAME
    (a NAME given as lfcs-NAME is the same NAME: the prefix is never doubled)."""
    from lfcs.cli.plugin_templates import files

    name = name.removeprefix("lfcs-")
    if not NAME.match(name) or len(name) > 40:
        raise click.BadParameter("lower-case letters and digits, words joined by '-', "
                                 "at most 40 characters (e.g. 'people-filter')",
                                 param_hint="NAME")
    target = parent / f"lfcs-{name}"
    if not parent.is_dir():
        raise InputError(parent, "output folder does not exist")
    if target.exists():
        raise InputError(target, "already exists (choose another NAME or folder)")
    try:
        staging = Path(tempfile.mkdtemp(prefix=f".lfcs-{name}.", dir=parent))
    except OSError as exc:
        raise InputError(parent, f"cannot create a folder here ({exc.strerror or exc})") from None
    try:
        for rel, text in files(name, kind, __version__).items():
            (staging / rel).parent.mkdir(parents=True, exist_ok=True)
            (staging / rel).write_text(text, encoding="utf-8")
        staging.rename(target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    click.echo(f"wrote {target}/ (a {kind} called {name!r}); next: "
               f"pip install -e '{target}[test]' && python -m pytest {target}")
    return 0
