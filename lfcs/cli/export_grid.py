"""``lfcs export-grid``: a line map at one height as a ROS map_server occupancy grid.

Writes ``MAP.yaml`` and the PGM it names (same stem, same directory),
together and atomically, so the same plan can feed nav2 AMCL.
"""

from __future__ import annotations

from pathlib import Path

import click

from lfcs.cli.options import (COORDINATE, FiniteFloat, input_path, output_option, quiet_option,
                              stderr_console)
from lfcs.errors import InputError

__all__ = ["command"]


@click.command("export-grid")
@input_path("map_path", metavar="MAP")
@click.option("--height", type=COORDINATE, required=True, metavar="H",
              help="Scanning-plane height, metres: the faces that exist at H.")
@click.option("--resolution", type=FiniteFloat(0, 100, min_open=True, unit="m"), required=True, metavar="R", help="Cell size, metres.")
@output_option(help="Output YAML (the PGM is written beside it with the same stem).")
@click.option("--margin", type=FiniteFloat(0, 1000, unit="m"), default=1.0, show_default=True,
              help="Free border around the map, metres.")
@click.option("--include-glass", is_flag=True, help="Mark transparent faces as occupied.")
@quiet_option
def command(map_path: Path, height: float, resolution: float, output: Path, margin: float,
            include_glass: bool, quiet: bool):
    """Export a line map at height H as map.yaml + map.pgm (nav2 / AMCL)."""
    from lfcs.io.maps.mapjson import read_map
    from lfcs.io.maps.rosmap import write_ros_map
    from lfcs.mapping.grid import rasterize

    if output.suffix.lower() not in (".yaml", ".yml"):
        raise InputError(output, "the output must be a .yaml file (the .pgm goes beside it)")
    from lfcs.io.files.outputs import OutputGuard

    OutputGuard(inputs=[map_path], outputs={"-o": output, "PGM": output.with_suffix(".pgm")}
                ).check()
    if not (resolution > 0 and resolution < float("inf")):
        raise InputError(None, f"--resolution must be a positive number of metres, not {resolution}")
    if not margin >= 0:
        raise InputError(None, f"--margin must be >= 0 m, not {margin}")
    linemap = read_map(map_path)
    try:
        grid = rasterize(linemap, resolution=resolution, height=height, margin=margin,
                         include_transparent=include_glass)
    except ValueError as exc:
        raise InputError(map_path, str(exc)) from None
    pgm = write_ros_map(grid, output)
    if not quiet:
        rows, cols = grid.shape
        stderr_console().print(f"lfcs export-grid: {output} + {pgm.name}: {cols} x {rows} cells "
                               f"of {resolution:g} m, origin ({grid.origin[0]:.3f}, "
                               f"{grid.origin[1]:.3f}), height {height:g} m", markup=False,
                               soft_wrap=True)
    return 0
