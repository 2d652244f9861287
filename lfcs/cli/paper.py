"""``lfcs paper``: recompute results of the paper.

``lfcs paper correcting-power`` recomputes Tables 2 and 3 of §6.2 (the ratio
``R_{j/j1,j2}``, see ``docs/correcting-power.md``) and prints them beside the
paper's values with the deviations.
"""

from __future__ import annotations

from pathlib import Path

import click

from lfcs.cli.options import FiniteFloat, quiet_option, renamed
from lfcs.io.files.atomic import atomic_write_text
from lfcs.io.files.jsonfile import dump_json
from lfcs.io.results.reports import CorrectingPowerReport


@click.group("paper")
def command():
    """Recompute the paper's tables."""


def _recompute(setup: dict):
    import numpy as np

    from lfcs.noise import PolarNoise
    from lfcs.paper.correcting_power import (PAPER_SCAN, ScanGeometry, TableSampling,
                                             correcting_power_table)
    from lfcs.paper.tables import PAPER_TABLES, TABLE_ROWS

    sampling = TableSampling(rho1=setup["samples"], lateral=setup["samples"],
                             fraction=setup["fractions"])
    noise = PolarNoise(sigma_range=setup["sigma_range_m"],
                       sigma_bearing=float(np.deg2rad(setup["sigma_bearing_deg"])))
    scan = ScanGeometry(PAPER_SCAN.angle_min, PAPER_SCAN.angle_increment, PAPER_SCAN.count,
                        noise)
    out = {}
    for name in ("table2", "table3"):
        columns = list(PAPER_TABLES[name]["columns"])
        values = correcting_power_table(columns, TABLE_ROWS, sampling=sampling, scan=scan,
                                        formulation=setup["formulation"],
                                        measure=setup["measure"])
        paper = np.array(PAPER_TABLES[name]["values"])
        out[name] = {"rows": [int(r) if float(r).is_integer() else r for r in TABLE_ROWS],
                     "columns": columns,
                     "values": np.round(values, 4).tolist(),
                     "paper": paper.tolist(),
                     "max_abs_deviation": round(float(np.abs(values - paper).max()), 4)}
    return out


def _echo_table(name: str, table: dict) -> None:
    cols = table["columns"]
    click.echo(f"{name}: recomputed (paper) [deviation]; rows = line length, columns = rho_max-rho_min")
    click.echo("eps  " + "".join(f"{c:>20}" for c in cols))
    for r, vals, refs in zip(table["rows"], table["values"], table["paper"]):
        cells = "".join(f"{f'{v:.2f} ({p:.2f}) [{v - p:+.2f}]':>20}" for v, p in zip(vals, refs))
        click.echo(f"{f'{r} m':<5}{cells}")
    click.echo(f"max |deviation| = {table['max_abs_deviation']:.3f}\n")


@command.command("correcting-power")
@click.option("-o", "--output", "--json", "json_out", type=click.Path(dir_okay=False, path_type=Path),
              required=True, help="Output JSON with both tables and the paper's values.")
@click.option("--samples", type=click.IntRange(2, 51), default=11, show_default=True,
              help="Values of rho_j1 and of sigma_j per cell (uniform, end points included).")
@click.option("--fractions", type=click.IntRange(2, 51), default=7, show_default=True,
              help="Values of n1/n in [0.2, 0.8] per cell.")
@click.option("--formulation", type=click.Choice(["centre", "origin"]), default="centre",
              show_default=True, help="Line covariance: paper's Eq. 16 at the line centre, "
                                      "or the exact one at the sensor origin.")
@click.option("--measure", type=click.Choice(["det", "area"]), default="det", show_default=True,
              help="det R_j / det R_j1,j2, or its square root (ellipse area ratio).")
@click.option("--sigma-range", type=FiniteFloat(0, 10, min_open=True, unit="m"), default=0.026,
              show_default=True, help="Range noise std, metres (paper: 26 mm).")
@renamed("--sigma-bearing-deg", "sigma_bearing", old=("--sigma-bearing",),
         type=FiniteFloat(0, 45, min_open=True, unit="deg"), default=0.125,
              show_default=True, help="Bearing noise std, degrees (paper: 0.125).")
@quiet_option
def correcting_power(json_out, samples, fractions, formulation, measure, sigma_range,
                     sigma_bearing, quiet):
    """Recompute Tables 2 and 3 (R_j/j1,j2, §6.2) beside the paper's values."""
    from lfcs.io.files.outputs import OutputGuard

    guard = OutputGuard(outputs={"--json": json_out}).check()
    setup = {"scan": "180 deg at 0.5 deg (361 beams)", "sigma_range_m": sigma_range,
             "sigma_bearing_deg": sigma_bearing, "formulation": formulation, "measure": measure,
             "samples": samples, "fractions": fractions,
             "lateral_range_m": [-5.0, 5.0], "fraction_range": [0.2, 0.8]}
    tables = _recompute(setup)
    doc = {"setup": setup, **tables}
    CorrectingPowerReport.model_validate(doc)  # the published schema is what we write
    with guard.staged() as tmp:
        atomic_write_text(tmp[json_out], dump_json(doc))
    if not quiet:
        for name, table in tables.items():
            _echo_table(name, table)
    return 0


def _add_experiments() -> None:
    from lfcs.cli.paper_experiments import command as experiments

    command.add_command(experiments)


_add_experiments()
