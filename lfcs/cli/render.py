"""``lfcs render``: a picture of a line map (PNG, SVG or PDF) with its facing normals."""

from __future__ import annotations

from pathlib import Path

import click

from ..errors import InputError
from .options import ensure_output_dir, height_option, input_path, output_option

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
    from ..io.outputs import OutputGuard

    guard = OutputGuard(inputs=[map_path], outputs={"-o": output}).check()
    from ..io.mapjson import read_map

    linemap = read_map(map_path)
    if height is not None:
        linemap = linemap.at_height(height)
        if not len(linemap):
            raise InputError(map_path, f"no map line exists at height {height:g} m")
    with guard.staged() as tmp:
        _draw(linemap, tmp[output], fmt, color_by, not no_normals, dpi, map_path, height)
    return 0


def _draw(linemap, output, fmt, color_by, normals, dpi, map_path, height):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.atomic import atomic_outputs
    from ..render import draw_map

    matplotlib.rcParams["svg.hashsalt"] = "lfcs"  # reproducible SVG element ids
    fig, ax = plt.subplots(figsize=(10, 7))
    art = draw_map(ax, linemap, color_by=color_by, normals=normals)
    if art.legend:
        from matplotlib.lines import Line2D

        handles = [Line2D([], [], color=c, label=name) for name, c in art.legend[:20]]
        ax.legend(handles=handles, fontsize=7, loc="upper right", framealpha=0.8)
    if art.mappable is not None:
        fig.colorbar(art.mappable, ax=ax, label="top height z_max [m]")
    title = f"{Path(map_path).name}: {len(linemap)} lines"
    ax.set_title(title + (f" at {height:g} m" if height is not None else ""))
    fig.tight_layout()
    try:
        with atomic_outputs(output) as (tmp,):
            fig.savefig(tmp, format=fmt, dpi=dpi, metadata=_metadata(fmt))
    finally:
        plt.close(fig)


def _metadata(fmt):
    """No timestamps in the file, so renders are reproducible."""
    return {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}[fmt]
