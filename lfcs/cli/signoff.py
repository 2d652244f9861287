"""``lfcs signoff``: at which laser height does my robot localize in my building when it
is full of people?

For each crowd (``--people``) and run (``--runs``, seeds ``--seed`` + run), a
crowded walk on MAP (a native map or a plan converted on the fly, as ``lfcs
audit`` reads it) with one laser per ``--heights`` on the same robot, each
localized with :func:`lfcs.localize` and scored against the truth
(:mod:`lfcs.simulation.signoff`).  The table (error and lost time per height and
crowd) is printed and written as JSON (``lfcs-signoff``) and optionally CSV.
Tasks run here, on ``--jobs`` local processes or a Dask ``--scheduler``; the
results do not depend on which.
"""

from __future__ import annotations

import functools
from pathlib import Path

import click

from lfcs.cli.options import (CliState, FiniteFloat, executor_options, finite_floats,
                              input_path, provenance, quiet_option)

__all__ = ["command"]

_HEIGHT = FiniteFloat(0, 100, min_open=True, unit="m")


def _people(text: str) -> list[int]:
    values = []
    for part in text.split(","):
        part = part.strip()
        if not part.isdigit() or int(part) > 5000:
            raise click.BadParameter(f"{part!r} is not a count of people in 0..5000",
                                     param_hint="--people")
        values.append(int(part))
    return sorted(set(values))


def _check_heights(linemap, heights, path):
    from lfcs.errors import InputError

    for h in heights:
        if not len(linemap.at_height(h)):
            raise InputError(path, f"no map line exists at height {h:g} m")


def _echo(report):
    click.echo(f"{'height':>6} {'people':>6} {'/100m2':>6} {'runs':>4} {'scans':>6} "
               f"{'mean pos m':>10} {'max pos m':>9} {'mean hd deg':>11} {'max hd deg':>10} "
               f"{'lines':>5} {'lost s':>7} {'off s':>7}")
    for r in report.rows:
        click.echo(f"{r.height_m:>6g} {r.people:>6d} {r.people_per_100m2:>6.2f} {r.runs:>4d} "
                   f"{r.scans:>6d} {r.mean_position_m:>10.4f} {r.max_position_m:>9.3f} "
                   f"{r.mean_heading_deg:>11.3f} {r.max_heading_deg:>10.2f} "
                   f"{r.matched_per_scan:>5.2f} {r.lost_s:>7.2f} {r.off_s:>7.2f}")
    if report.best_height_m is not None:
        click.echo(f"best height in the densest crowd: {report.best_height_m:g} m "
                   f"(least time off by > {report.setup.off_threshold_m:g} m, then mean error)")


@click.command("signoff")
@input_path("map_path", metavar="MAP")
@click.option("--heights", default="0.3,2.0", show_default=True, metavar="H1,H2,...",
              help="Laser heights on the robot, metres.")
@click.option("--people", "people_text", default="0,10,30", show_default=True,
              metavar="N1,N2,...", help="Crowds: people walking at once.")
@click.option("--seconds", type=FiniteFloat(0, 1e6, min_open=True, unit="s"), default=60.0,
              show_default=True, help="Duration of each walk, seconds.")
@click.option("--runs", type=click.IntRange(1, 1000), default=3, show_default=True,
              help="Walks (seeds) per crowd.")
@click.option("--seed", type=click.IntRange(0, 2**62), default=0, show_default=True,
              help="Seed of run 0 (run i uses seed + i).")
@click.option("--clutter", type=FiniteFloat(0, 100), default=0.0, show_default=True,
              help="Unmapped movable objects per 100 m² of free space.")
@click.option("--off-threshold", type=FiniteFloat(0, 1000, min_open=True, unit="m"),
              default=0.5, show_default=True, help="A scan is off above this position error, metres.")
@click.option("--layer-config", type=click.Path(dir_okay=False, path_type=Path), default=None,
              metavar="FILE", help="Layer config for plans (heights, glass).")
@click.option("--reader", default=None, metavar="NAME", help="Plan reader (default: by suffix).")
@click.option("--storey", default=None, metavar="NAME|INDEX",
              help="Building models (IFC): the storey walked; its spaces are the free space.")
@click.option("-o", "--output", "--json", "json_path", required=True,
              type=click.Path(dir_okay=False, path_type=Path), help="The report (lfcs-signoff).")
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="The table as CSV.")
@executor_options
@quiet_option
@click.pass_obj
def command(state: CliState, map_path, heights, people_text, seconds, runs, seed, clutter,
            off_threshold, layer_config, reader, storey, json_path, csv_path, jobs, scheduler,
            quiet):
    """Error and lost time of a crowded walk in MAP per laser height and crowd."""
    from lfcs.cli.audit import load_audit_map
    from lfcs.io.files.outputs import OutputGuard
    from lfcs.limits import check_limit
    from lfcs.parallel import check_executor_options

    heights = sorted(set(finite_floats(heights, "--heights", kind=_HEIGHT)))
    people = _people(people_text)
    check_executor_options(jobs, scheduler)
    guard = OutputGuard(inputs=[map_path, layer_config],
                        outputs={"--json": json_path, "--csv": csv_path}).check()
    check_limit(map_path, "sim_scans", len(heights) * len(people) * runs * (int(seconds * 4) + 1),
                "heights x crowds x --runs x --seconds x 4 Hz")
    linemap = load_audit_map(state, map_path, layer_config=layer_config, reader=reader,
                             quiet=True, heights=heights, storey=storey)
    _check_heights(linemap, heights, map_path)
    report = _report(linemap, map_path, heights, people, seconds, runs, seed, clutter,
                     off_threshold, jobs, scheduler)
    _write(guard, report, json_path, csv_path)
    if not quiet:
        _echo(report)
    return 0


def _report(linemap, map_path, heights, people, seconds, runs, seed, clutter, threshold, jobs,
            scheduler):
    from lfcs.facade import localize
    from lfcs.io.results.signoff_json import SignoffReport
    from lfcs.parallel import run_tasks
    from lfcs.simulation import signoff

    task = functools.partial(signoff.signoff_task, linemap=linemap, heights=heights,
                             seconds=seconds, seed=seed, localize=localize, clutter=clutter,
                             threshold=threshold, source=str(map_path))
    results = run_tasks(task, [(p, i) for p in people for i in range(runs)], jobs=jobs,
                        scheduler=scheduler)
    rows = signoff.signoff_rows(results, heights, people)
    setup = {"map": str(map_path), "heights_m": heights, "people": people, "runs": runs,
             "seconds": seconds, "seed": seed, "clutter_per_100m2": clutter,
             "off_threshold_m": threshold, "route": "random",
             "laser": "180 deg, 361 beams, 80 m, 26 mm, 0.125 deg, 4 Hz"}
    return SignoffReport(**provenance(), setup=setup,
                         rows=rows, best_height_m=signoff.best_height(rows))


def _write(guard, report, json_path, csv_path):
    from lfcs.io.files.atomic import atomic_write_text
    from lfcs.io.files.jsonfile import dump_json
    from lfcs.io.results.signoff_json import signoff_csv

    with guard.staged() as tmp:
        atomic_write_text(tmp[json_path], dump_json(report.model_dump(mode="json")))
        if csv_path is not None:
            atomic_write_text(tmp[csv_path], signoff_csv(report))
