"""``lfcs paper experiments``: §6 of the paper on generated worlds, beside its values.

Table 4 (moving robot, four room sizes), Fig. 8 (still robot), Table 1
(Upsilon in rooms and corridors with people) and the features per scan.
Tasks run here, on ``--jobs`` local processes or on a Dask ``--scheduler``
(:mod:`lfcs.parallel`); each is seeded by its index, so the results do not
depend on the executor.
"""

from __future__ import annotations

import dataclasses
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


def _grid(text: str):
    """``"1,5,15/0,8,16"`` -> people and clutter densities per 100 m² (each ``0..100``)."""
    from lfcs.cli.options import finite_floats

    parts = text.split("/")
    if len(parts) != 2:
        raise click.BadParameter(f"{text!r}: expected PEOPLE,.../CLUTTER,...",
                                 param_hint="--table1-grid")
    people, clutter = (sorted(set(finite_floats(t, "--table1-grid", kind=DENSITY)))
                       for t in parts)
    return people, clutter


#: A density per 100 m² (people or clutter boxes).
DENSITY = FiniteFloat(0, 100, unit="/100 m2")


#: Corridor fixtures per 10 m (``lfcs.simulation.paper_rooms.paper_corridor``).
PER_10M = FiniteFloat(0, 10, unit="per 10 m")


def _table1_job(kind, seed, scans, people=5.0, clutter=8.0, fixtures=()):
    """``(key, job)`` of one Table 1 task; equal keys are equal tasks (run once)."""
    from lfcs.paper import experiments as ex

    fn = functools.partial(ex.table1_task, people_per_100m2=people, clutter_per_100m2=clutter,
                           fixtures=dict(fixtures) or None, localize=_localize)
    return (kind, seed, scans, people, clutter if kind == "room" else 0.0, fixtures), \
        (fn, (kind, seed, scans))


def _fixture_sets(door_frames, signs, doorways) -> dict:
    """``{"none": {}, kind: {kind: per_10m}, ..., "all": {...}}`` of the non-zero kinds."""
    kinds = {k: v for k, v in (("door_frames", door_frames), ("signs", signs),
                               ("doorways", doorways)) if v > 0}
    sets = {"none": {}, **{k: {k: v} for k, v in kinds.items()}}
    if len(kinds) > 1:
        sets["all"] = kinds
    return sets


def _jobs(runs, seconds, fig8_seconds, table1_scans, sizes, grid, fixture_sets):
    """Per part of the report, its ``(key, job)`` list."""
    from lfcs.paper import experiments as ex

    t4 = functools.partial(ex.table4_task, localize=_localize)
    f8 = functools.partial(ex.fig8_task, localize=_localize)
    seeds = [9000 + i for i in range(runs)]
    return {"table4": [(("t4", s, flag, 1000 * i + k), (t4, (s, flag, 1000 * i + k, seconds)))
                       for k, s in enumerate(sizes) for i in range(runs) for flag in (True, False)],
            "fig8": [(("f8", flag, 5000 + i), (f8, (flag, 5000 + i, fig8_seconds)))
                     for i in range(runs) for flag in (True, False)],
            "table1": [_table1_job(kind, s, table1_scans) for s in seeds
                       for kind in ("room", "corridor")],
            "table1_band": [_table1_job("room", s, table1_scans, p, c) for p in grid[0]
                            for c in grid[1] for s in seeds],
            "corridors": [_table1_job("corridor", s, table1_scans, p, 0.0, tuple(fx.items()))
                          for p in grid[0] for fx in fixture_sets.values() for s in seeds]}


def _run_once(todo, jobs, scheduler) -> dict:
    """Run every distinct job of ``todo`` once; per part, its results in order."""
    from lfcs.parallel import run_tasks

    index, flat = {}, []
    for part in todo.values():
        for key, job in part:
            if key not in index:
                index[key] = len(flat)
                flat.append(job)
    results = list(run_tasks(_call, flat, jobs=jobs, scheduler=scheduler))
    return {name: [results[index[key]] for key, _ in part] for name, part in todo.items()}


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
    _echo_band(doc["table1_band"])
    fp = doc["features_per_scan"]
    click.echo(f"\nmatched features per scan: LFCS {fp['lfcs']:.2f} {_ci(fp['lfcs_interval'])}, "
               f"not LFCS {fp['not_lfcs']:.2f} {_ci(fp['not_lfcs_interval'])} "
               "(paper: 2-3 and 18-19)")
    _echo_features_band(doc["features_band"])
    _echo_corridors(doc["corridor_fixtures"])
    _echo_fig8(doc["fig8"])


def _echo_features_band(band):
    click.echo(f"\nLines matched per scan in the Table 1 rooms, still robot [{band['interval']}] "
               "(paper: top 2-3, bottom 18-19; extracted in brackets)")
    click.echo(f"{'people':>7}{'clutter':>8}  {'top 2.0 m':<26}{'bottom 0.1 m':<26}")
    for c in band["cells"]:
        cells = [f"{c[v]['matched']['mean']:.2f} {_ci(c[v]['matched'])} "
                 f"({c[v]['extracted']['mean']:.1f})" for v in ("top", "bottom")]
        click.echo(f"{c['people_per_100m2']:>7g}{c['clutter_per_100m2']:>8g}  "
                   + "".join(f"{x:<26}" for x in cells))


def _echo_corridors(cf):
    click.echo(f"\nCorridors {cf['corridor_m'][0]:g} x {cf['corridor_m'][1]:g} m with and "
               f"without fixtures: Upsilon top/bottom, top/mid [{cf['interval']}], paired "
               f"difference to the bare corridor (paper {cf['paper']['top_bottom']['mean']:.2f}"
               f" / {cf['paper']['top_mid']['mean']:.2f})")
    click.echo(f"{'people':>7}  {'fixtures':<12}{'top/bottom':<21}{'top/mid':<21}"
               f"{'d top/bottom':<21}lines top/bottom")
    for c in cf["cells"]:
        cells = [f"{c[n]['mean']:.2f} {_ci(c[n])}" for n in ("top_bottom", "top_mid")]
        d = c["vs_none"]["top_bottom"]
        f = c["features"]
        lines = "" if not f else f"{f['top']['matched']['mean']:.2f} / " \
            f"{f['bottom']['matched']['mean']:.2f}"
        diff = "" if c["fixtures"] == "none" else f"{d['mean']:+.3f} {_ci(d)}"
        click.echo(f"{c['people_per_100m2']:>7g}  {c['fixtures']:<12}"
                   + "".join(f"{x:<21}" for x in cells) + f"{diff:<21}{lines}")


def _ci(cell) -> str:
    if cell["low"] is None:
        return "[no interval: 1 seed]"
    return f"[{cell['low']:.2f}, {cell['high']:.2f}]"


def _echo_band(band):
    click.echo(f"\nTable 1 band, rooms: Upsilon mean [{band['interval']}] "
               f"(paper {band['paper']['top_bottom']['mean']:.2f} top/bottom, "
               f"{band['paper']['top_mid']['mean']:.2f} top/mid, density {band['paper_density']})")
    click.echo(f"{'people':>7}{'clutter':>8}  {'top/bottom':<24}{'top/mid':<24}")
    for c in band["cells"]:
        cells = [f"{c[n]['mean']:.2f} {_ci(c[n])}" for n in ("top_bottom", "top_mid")]
        click.echo(f"{c['people_per_100m2']:>7g}{c['clutter_per_100m2']:>8g}  "
                   + "".join(f"{x:<24}" for x in cells))


def _never(v, fmt="{:.2f} s") -> str:
    return "never" if v is None else fmt.format(v)


def _echo_fig8(f8):
    click.echo(f"\nFig. 8 (still robot, 40 m room), per run, xy error < "
               f"{f8['threshold_m'] * 100:g} cm:")
    click.echo(f"{'case':<9}{'seed':>6}{'start m':>9}{'reach':>9}{'stay':>9}{'max after m':>13}")
    for key in ("lfcs", "not_lfcs"):
        for run in f8[key]["runs"]:
            click.echo(f"{key.replace('_', ' '):<9}{run['seed']:>6}{run['start_m']:>9.3f}"
                       f"{_never(run['reach_s']):>9}{_never(run['stay_s']):>9}"
                       f"{_never(run['max_after_reach_m'], '{:.4f}'):>13}")
        st = {n: f8[key][n] for n in ("reach_s", "stay_s", "max_after_reach_m")}
        click.echo(f"{key.replace('_', ' '):<9} mean ± std (never): " + ", ".join(
            f"{n} {_never(v['mean'], '{:.3f}')} ± {_never(v['std'], '{:.3f}')} ({v['never']})"
            for n, v in st.items()) + f"; climbs back in {f8[key]['climbs_back']} run(s)")


def _people_check(path, people: int = 5, scans: int = 400, seed: int = 7000) -> dict:
    """People statistics of the real ``path`` and of simulated scans from its laser."""
    import math

    import numpy as np

    from lfcs.io.logs.scantext import read_scans_text
    from lfcs.paper import people_check as pc
    from lfcs.paper.experiments import LEG_LASER, people_scans_task

    events = list(read_scans_text(path))
    if not events:
        raise click.BadParameter(f"{path}: no scan", param_hint="--people-scans")
    first = events[0].scan
    if any(len(e.scan) != len(first) for e in events):
        raise click.BadParameter(f"{path}: scans of different beam counts",
                                 param_hint="--people-scans")
    real = pc.people_statistics(np.array([e.scan.ranges for e in events]), first.bearings,
                                first.range_max)
    fov = first.angle_increment * (len(first) - 1)
    laser = dataclasses.replace(LEG_LASER, fov=fov, beams=len(first),
                                range_max=first.range_max)
    sim = people_scans_task(seed, scans, people, laser=laser)
    simulated = pc.people_statistics(sim["ranges"], sim["bearings"], laser.range_max)
    return {"real": real, "simulated": simulated, "inside_real_p10_p90": pc.compare(real, simulated),
            "simulation": {"people": people, "scans": scans, "seed": seed, "room_m": [8.0, 6.0],
                           "height_m": laser.height, "fov_deg": round(math.degrees(fov), 3),
                           "beams": laser.beams, "range_max_m": laser.range_max}}


def _echo_people(pc):
    click.echo("\nPeople as the laser sees them: real median [p10, p90] | simulated median "
               "(inside the real band?)")
    for name, inside in pc["inside_real_p10_p90"].items():
        r, s = pc["real"][name], pc["simulated"][name]
        click.echo(f"{name:<33}{r['median']:>9.3f} [{r['p10']:.3f}, {r['p90']:.3f}] | "
                   f"{s['median']:.3f} ({'yes' if inside else 'no'})")


def _document(res, setup, grid, fixture_sets) -> dict:
    """The report of the sweep's results ``res`` (per part, as :func:`_run_once`)."""
    from lfcs.paper import experiment_tables as tables

    return {"setup": setup, "table4": tables.table4(res["table4"]),
            "table1": tables.table1(res["table1"]),
            "table1_band": tables.table1_band(res["table1_band"], *grid),
            "features_band": tables.features_band(res["table1_band"], *grid),
            "corridor_fixtures": tables.corridor_fixtures(res["corridors"], grid[0],
                                                          fixture_sets),
            "fig8": tables.fig8(res["fig8"]),
            "features_per_scan": tables.features_per_scan(res["table4"])}


#: The figures of ``--png DIR``: file name -> (writer in lfcs.io.figures.experiments, section).
FIGURES = {"fig8.png": ("write_fig8_png", "fig8"),
           "table1-band.png": ("write_band_png", "table1_band"),
           "features-band.png": ("write_features_band_png", "features_band")}


@click.command("experiments")
@click.option("--runs", type=click.IntRange(1, 1000), default=3, show_default=True,
              help="Seeds per room size and case.")
@click.option("--seconds", type=FiniteFloat(1, 3600, unit="s"), default=60.0, show_default=True,
              help="Duration of each moving-robot run, seconds.")
@click.option("--fig8-seconds", type=FiniteFloat(1, 3600, unit="s"), default=15.0,
              show_default=True, help="Duration of each still-robot run, seconds.")
@click.option("--table1-scans", type=click.IntRange(1, 100000), default=40, show_default=True,
              help="Scan triples per Table 1 run.")
@click.option("--table1-grid", default="0,1,5,15/0,8,16", show_default=True,
              metavar="PEOPLE,.../CLUTTER,...",
              help="Crowd and clutter densities per 100 m² of the Table 1 band (rooms; the "
                   "corridors take the crowds; 0 = nobody); --runs seeds and --table1-scans "
                   "scans per cell.")
@click.option("--corridor-door-frames", type=PER_10M, default=2.0, show_default=True,
              help="Door jamb pairs per 10 m of each corridor wall (0-2.2 m), for the "
                   "corridors with and without fixtures; 0: not tried.")
@click.option("--corridor-signs", type=PER_10M, default=3.0, show_default=True,
              help="Hanging signs / ceiling fixtures (1.9-2.4 m), per 10 m of corridor; 0: "
                   "not tried.")
@click.option("--corridor-doorways", type=FiniteFloat(0, 5, unit="per 10 m"), default=1.0, show_default=True,
              help="Open doorways on offices (0.9 m, lintel at 2.1 m) per 10 m of each "
                   "corridor wall; 0: not tried.")
@click.option("--people-scans", type=click.Path(exists=True, dir_okay=False, path_type=Path),
              default=None, help="Real scans of people walking past a still laser "
              "(.scans.txt[.gz], e.g. leg-tracker-people): their people statistics beside "
              "simulated ones from the same laser (docs/simulation.md).")
@executor_options
@click.option("-o", "--output", "--json", "json_out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write every table and figure's numbers as JSON.")
@click.option("--png", "png_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Directory for fig8.png, table1-band.png and features-band.png.")
@quiet_option
def command(runs, seconds, fig8_seconds, table1_scans, table1_grid, corridor_door_frames,
            corridor_signs, corridor_doorways, people_scans, jobs, scheduler, json_out, png_dir,
            quiet):
    """Reproduce §6 (Tables 4 and 1, Fig. 8, features per scan) beside the paper's values."""
    from lfcs.io.figures import experiments as figures
    from lfcs.io.files.jsonfile import dump_json
    from lfcs.io.files.atomic import atomic_write_text
    from lfcs.io.files.outputs import OutputGuard
    from lfcs.paper import experiment_tables as tables
    from lfcs.parallel import check_executor_options

    check_executor_options(jobs, scheduler)
    grid = _grid(table1_grid)
    sets = _fixture_sets(corridor_door_frames, corridor_signs, corridor_doorways)
    pngs = {} if png_dir is None else {png_dir / name: spec for name, spec in FIGURES.items()}
    guard = OutputGuard(inputs=[people_scans], outputs={"--json": json_out},
                        directories={"--png": png_dir})
    for path in pngs:
        guard.add_output(path, "--png")
    guard.check()
    people = None if people_scans is None else _people_check(people_scans)   # bad input first
    res = _run_once(_jobs(runs, seconds, fig8_seconds, table1_scans, tables.SIZES, grid, sets),
                    jobs, scheduler)
    setup = {"runs": runs, "seconds": seconds, "fig8_seconds": fig8_seconds,
             "table1_scans": table1_scans,
             "table1_grid": {"people_per_100m2": grid[0], "clutter_per_100m2": grid[1]},
             "corridor_fixtures_per_10m": {k: v for d in sets.values() for k, v in d.items()},
             "lfcs_height_m": 2.0, "low_height_m": 0.5,
             "laser": "180 deg, 361 beams, 26 mm, 0.125 deg, 4 Hz, 80 m"}
    doc = _document(res, setup, grid, sets)
    if people is not None:
        doc["people_check"] = people
    with guard.staged() as tmp:
        if json_out is not None:
            atomic_write_text(tmp[json_out], dump_json(doc))
        for path, (writer, section) in pngs.items():
            getattr(figures, writer)(tmp[path], doc[section])
    if not quiet:
        _echo(doc)
        if people_scans is not None:
            _echo_people(doc["people_check"])
    return 0
