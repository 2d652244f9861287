"""``lfcs export-grid``: a line map at one height as a ROS map_server occupancy grid.

Writes ``MAP.yaml`` and the PGM it names (same stem, same directory),
together and atomically, so the same plan can feed nav2 (AMCL and the
planners): unknown outside the building (:func:`lfcs.mapping.grid.closed_inside`
of the faces at every height), free inside, occupied where a face at the
height lies and in wall bodies; glass is occupied unless ``--glass free``.
"""

from __future__ import annotations

from pathlib import Path

import click

from lfcs.audit.envelope import DEFAULT_DOOR_GAP  # the audit's inside, the grid's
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
              help="Border around the map, metres.")
@click.option("--glass", type=click.Choice(["occupied", "free"]), default="occupied",
              show_default=True,
              help="Transparent faces: occupied (a robot cannot drive through glass) or left "
                   "out (free, as the laser sees them).")
@click.option("--include-glass", is_flag=True, hidden=True,
              help="Kept for old scripts: the same as --glass occupied (the default).")
@click.option("--outside", type=click.Choice(["unknown", "free"]), default="unknown",
              show_default=True,
              help="Cells outside the building: unknown (nav2 plans inside only) or free "
                   "(every cell no face crosses, the grid of before).")
@click.option("--door-gap", type=FiniteFloat(0, 100, unit="m"), default=DEFAULT_DOOR_GAP,
              show_default=True, metavar="M",
              help="Widest opening closed to tell the inside from outdoors, metres.")
@quiet_option
def command(map_path: Path, height: float, resolution: float, output: Path, margin: float,
            glass: str, include_glass: bool, outside: str, door_gap: float, quiet: bool):
    """Export a line map at height H as map.yaml + map.pgm (nav2: AMCL and planners)."""
    from lfcs.io.files.outputs import OutputGuard
    from lfcs.io.maps.mapjson import read_map
    from lfcs.io.maps.rosmap import write_ros_map
    from lfcs.mapping.grid import rasterize

    if output.suffix.lower() not in (".yaml", ".yml"):
        raise InputError(output, "the output must be a .yaml file (the .pgm goes beside it)")
    OutputGuard(inputs=[map_path], outputs={"-o": output, "PGM": output.with_suffix(".pgm")}
                ).check()
    linemap = read_map(map_path)
    with_glass = glass == "occupied" or include_glass
    try:
        grid = rasterize(linemap, resolution=resolution, height=height, margin=margin,
                         include_transparent=with_glass,
                         door_gap=door_gap if outside == "unknown" else None)
    except ValueError as exc:
        raise InputError(map_path, str(exc)) from None
    pgm = write_ros_map(grid, output)
    if not quiet:
        rows, cols = grid.shape
        stderr_console().print(f"lfcs export-grid: {output} + {pgm.name}: {cols} x {rows} cells "
                               f"of {resolution:g} m, origin ({grid.origin[0]:.3f}, "
                               f"{grid.origin[1]:.3f}), height {height:g} m; outside: {outside}; "
                               f"glass {'occupied' if with_glass else 'free'}", markup=False,
                               soft_wrap=True)
    return 0

