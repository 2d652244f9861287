"""``lfcs schema``: write the JSON Schemas of every lfcs file format."""

from __future__ import annotations

from pathlib import Path

import click

from lfcs.io.files.atomic import atomic_write_text
from lfcs.io.schemas import schema_documents


@click.command("schema")
@click.option("-d", "--dir", "directory", type=click.Path(file_okay=False, path_type=Path),
              default=Path("schemas"), show_default=True, help="Directory to write into.")
@click.option("--check", is_flag=True, help="Only check that the files are up to date (exit 1 if not).")
def command(directory: Path, check: bool):
    """Write (or check) the JSON Schemas generated from the pydantic models."""
    docs = schema_documents()
    if check:
        stale = [n for n, text in docs.items()
                 if not (directory / n).exists() or (directory / n).read_text("utf-8") != text]
        for name in stale:
            click.echo(f"stale: {directory / name}", err=True)
        return 1 if stale else 0
    from lfcs.io.files.outputs import OutputGuard

    if directory.exists() and not directory.is_dir():
        from lfcs.errors import InputError

        raise InputError(directory, "--dir exists and is not a directory")
    directory.mkdir(parents=True, exist_ok=True)
    guard = OutputGuard(outputs=[directory / name for name in docs]).check()
    with guard.staged() as tmp:  # every schema or none
        for name, text in docs.items():
            atomic_write_text(tmp[directory / name], text)
    for name in docs:
        click.echo(f"wrote {directory / name}")
    return 0
