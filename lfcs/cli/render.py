"""``lfcs render``: a picture of a line map (PNG, SVG or PDF) with its facing normals."""

from __future__ import annotations

from pathlib import Path

import click

from lfcs.cli.options import height_option, input_path, output_option
from lfcs.errors import InputError

__all__ = ["command", "FORMATS"]

#: Output suffix -> matplotlib format.
FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}


@click.command("render")
@input_path("map_path", metavar="MAP")
@output_option(help="Output picture: .png, .svg or .pdf.")
@height_option
@click.option("--color-by", type=click.Choice(["layer", "height"]), default="layer",
              show_default=True, help="Colour faces by layer or by top height.")
@click.option("--no-normals", is_flag=True, help="Do not draw the free-space normal ticks.")
@click.option("--dpi", type=click.IntRange(10, 1200), default=150, show_default=True,
              help="PNG resolution (10 to 1200).")
def command(map_path: Path, output: Path, height, color_by: str, no_normals: bool, dpi: int):
    """Draw a line map: faces coloured by layer or height, normals towards free space."""
    fmt = FORMATS.get(output.suffix.lower())
    if fmt is None:
        raise InputError(output, f"unknown picture format {output.suffix!r} "
                                 f"(use {', '.join(FORMATS)})")
    from lfcs.io.files.outputs import OutputGuard

    guard = OutputGuard(inputs=[map_path], outputs={"-o": output}).check()
    from lfcs.io.figures.maps import write_map_picture
    from lfcs.io.maps.mapjson import read_map

    linemap = read_map(map_path)
    if height is not None:
        linemap = linemap.at_height(height)
        if not len(linemap):
            raise InputError(map_path, f"no map line exists at height {height:g} m")
    with guard.staged() as tmp:
        write_map_picture(linemap, tmp[output], fmt, color_by, not no_normals, dpi, map_path,
                          height)
    shown = f" at {height:g} m" if height is not None else ""
    click.echo(f"wrote {output} ({len(linemap)} faces{shown})")
    return 0


