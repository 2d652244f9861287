"""``lfcs paper experiments``: §6 of the paper on generated worlds, beside its values.

Table 4 (moving robot, four room sizes), Fig. 8 (still robot), Table 1
(Upsilon in rooms and corridors with people) and the features per scan.
Tasks run here, on ``--jobs`` local processes or on a Dask ``--scheduler``
(:mod:`lfcs.parallel`); each is seeded by its index, so the results do not
depend on the executor.
"""

from __future__ import annotations

import functools
from pathlib import Path

import click

from lfcs.cli.options import FiniteFloat, executor_options, quiet_option


def _localize(linemap, events, **kwargs):
    """The EKF with the installed plugins (a top-level function: picklable)."""
    from lfcs.facade import localize

    return localize(linemap, events, **kwargs)


def _call(job):
    fn, args = job
    return fn(*args)


def _jobs(runs, seconds, fig8_seconds, table1_scans, sizes):
    from lfcs.paper import experiments as ex

    t4 = functools.partial(ex.table4_task, localize=_localize)
    f8 = functools.partial(ex.fig8_task, localize=_localize)
    jobs = {"table4": [(t4, (s, flag, 1000 * i + k, seconds)) for k, s in enumerate(sizes)
                       for i in range(runs) for flag in (True, False)],
            "fig8": [(f8, (flag, 5000 + i, fig8_seconds)) for i in range(runs)
                     for flag in (True, False)],
            "table1": [(ex.table1_task, (kind, 9000 + i, table1_scans)) for i in range(runs)
                       for kind in ("room", "corridor")]}
    return jobs


def _echo(doc):
    t4 = doc["table4"]
    click.echo("Table 4: mean positioning error during motion, simulated mean ± std over "
               f"{t4['lfcs']['seeds'][0]} seed(s) (paper)")
    click.echo("               " + "".join(f"{f'{s} x {s}':>24}" for s in t4["sizes_m"]))
    for c in ("x", "y", "theta"):
        for key in ("not_lfcs", "lfcs"):
            cells = "".join(f"{f'{v:.4f} ± {d:.4f} ({p:.3f})':>24}"
                            for v, d, p in zip(t4[key][c], t4[key]["std"][c],
                                               t4["paper"][key][c]))
            click.echo(f"{c:<6}{key.replace('_', ' '):<9}{cells}")
    t1 = doc["table1"]
    click.echo("\nTable 1: Upsilon mean/std, simulated (paper)")
    for name in ("top_bottom", "top_mid", "mid_bottom"):
        cells = "".join(f"{k}: {t1[k][name]['mean']:.2f}/{t1[k][name]['std']:.2f} "
                        f"({t1['paper'][k][name]['mean']:.2f}/{t1['paper'][k][name]['std']:.2f})  "
                        for k in ("rooms", "corridors"))
        click.echo(f"{name:<11} {cells}")
    fp, f8 = doc["features_per_scan"], doc["fig8"]
    click.echo(f"\nmatched features per scan: LFCS {fp['lfcs']:.2f}, not LFCS {fp['not_lfcs']:.2f} "
               "(paper: 2-3 and 18-19)")
    click.echo(f"Fig. 8 (still robot, 40 m room): time to < 1 cm: LFCS "
               f"{f8['lfcs']['mean_time_to_1cm_s']:.2f} s, not LFCS "
               f"{f8['not_lfcs']['mean_time_to_1cm_s']:.2f} s")


@click.command("experiments")
@click.option("--runs", type=click.IntRange(1, 1000), default=3, show_default=True,
              help="Seeds per room size and case.")
@click.option("--seconds", type=FiniteFloat(1, 3600, unit="s"), default=60.0, show_default=True,
              help="Duration of each moving-robot run, seconds.")
@click.option("--fig8-seconds", type=FiniteFloat(1, 3600, unit="s"), default=15.0,
              show_default=True, help="Duration of each still-robot run, seconds.")
@click.option("--table1-scans", type=click.IntRange(1, 100000), default=40, show_default=True,
              help="Scan triples per Table 1 run.")
@executor_options
@click.option("-o", "--output", "--json", "json_out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write every table and figure's numbers as JSON.")
@click.option("--png", "png_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Directory for fig8.png.")
@quiet_option
def command(runs, seconds, fig8_seconds, table1_scans, jobs, scheduler, json_out, png_dir,
            quiet):
    """Reproduce §6 (Tables 4 and 1, Fig. 8, features per scan) beside the paper's values."""
    from lfcs.io.figures.experiments import write_fig8_png
    from lfcs.io.files.jsonfile import dump_json
    from lfcs.io.files.atomic import atomic_write_text
    from lfcs.io.files.outputs import OutputGuard
    from lfcs.paper import experiment_tables as tables
    from lfcs.parallel import check_executor_options, run_tasks

    check_executor_options(jobs, scheduler)
    png = None if png_dir is None else png_dir / "fig8.png"
    guard = OutputGuard(outputs={"--json": json_out, "--png": png},
                        directories={"--png": png_dir}).check()
    todo = _jobs(runs, seconds, fig8_seconds, table1_scans, tables.SIZES)
    flat = [j for part in todo.values() for j in part]
    results = iter(run_tasks(_call, flat, jobs=jobs, scheduler=scheduler))
    res = {k: [next(results) for _ in v] for k, v in todo.items()}
    doc = {"setup": {"runs": runs, "seconds": seconds, "fig8_seconds": fig8_seconds,
                     "table1_scans": table1_scans, "lfcs_height_m": 2.0, "low_height_m": 0.5,
                     "laser": "180 deg, 361 beams, 26 mm, 0.125 deg, 4 Hz, 80 m"},
           "table4": tables.table4(res["table4"]), "table1": tables.table1(res["table1"]),
           "fig8": tables.fig8(res["fig8"]), "features_per_scan": tables.features_per_scan(
               res["table4"])}
    with guard.staged() as tmp:
        if json_out is not None:
            atomic_write_text(tmp[json_out], dump_json(doc))
        if png is not None:
            write_fig8_png(tmp[png], doc["fig8"])
    if not quiet:
        _echo(doc)
    return 0
