"""``lfcs simulate``: a log and its ground truth from a map with clutter and people.

The world is MAP's faces with their height intervals, ``--clutter`` unmapped
boxes per 100 m² and ``--people`` walkers (:mod:`lfcs.simulation`); the robot
follows ``--route`` with drifting odometry starting at the true start pose
and a laser at ``--height``; ``--second-height H2 --second-log LOG2`` adds a
second laser on the same robot (same truth, odometry and crowd; LOG2 is a log
of its own that ``lfcs run --height H2`` reads, and LOG does not change).  The
same ``--seed`` gives the same bytes.  ``--mcap`` also localizes the first
laser's log as it is written (the pipeline of ``lfcs run``, from the true start
pose) and records the run with the truth for Foxglove.  MAP may also be a plan
or a building model, read as ``lfcs audit`` reads it
(:func:`lfcs.cli.audit.load_audit_map`; ``--storey`` of an IFC model, whose
spaces become the free space).
"""

from __future__ import annotations

import math
from pathlib import Path

import click

from lfcs.cli.options import (COORDINATE, FiniteFloat, finite_floats, mcap_option, quiet_option,
                              renamed)


def _parse_route(text: str):
    if text in ("random", "still"):
        return text
    points = [finite_floats(p, "--route", count=2, kind=COORDINATE) for p in text.split(";")]
    return points


def _spec(height, fov, beams, range_max, rate, sigma_range, sigma_bearing, odom_rate,
          scale_error, heading_drift):
    from lfcs.noise import PolarNoise
    from lfcs.simulation.robot import LaserSpec, OdometrySpec

    noise = PolarNoise(sigma_range=sigma_range, sigma_bearing=math.radians(sigma_bearing))
    laser = LaserSpec(height=height, fov=math.radians(fov), beams=beams, range_max=range_max,
                      noise=noise, rate=rate)
    return laser, OdometrySpec(rate=odom_rate, scale_error=scale_error,
                               heading_drift=heading_drift)


def _check_log_name(option, path):
    from lfcs.errors import ConfigError

    if path is not None and not path.name.endswith((".jsonl", ".jsonl.gz")):
        raise ConfigError(None, f"{option} {path}: the log must end in .jsonl or .jsonl.gz")


def _check_second(second_height, second_log):
    from lfcs.errors import ConfigError

    if (second_height is None) != (second_log is None):
        raise ConfigError(None, "--second-height and --second-log go together")
    _check_log_name("--second-log", second_log)


def _tap(writers, streams, truth, counts):
    """Write every event of the scenario to its log(s), keep the first laser's truth rows,
    and yield the events of the first laser's log."""
    for k, event, row in streams:
        for j, write in enumerate(writers):
            if k is None or k == j:
                write(event)
                counts[j] += 1
        if k == 0:
            truth.append(row)
        if k is None or k == 0:
            yield event


def _write(tmp, out_path, second_log, streams, record=None):
    """Stream the scenario's events into the log(s), through ``record(events, truth)`` when
    recording; returns the records written per log and the truth rows of the first laser."""
    from contextlib import ExitStack

    from lfcs.io.logs.jsonl_log import jsonl_log_writer

    truth, counts = [], [0, 0]
    with ExitStack() as stack:
        writers = [stack.enter_context(jsonl_log_writer(tmp[p]))
                   for p in (out_path, second_log) if p is not None]
        events = _tap(writers, streams, truth, counts)
        if record is None:
            for _ in events:
                pass
        else:
            record(events, truth)
    return counts, truth


def _pipeline_config(config_path):
    from lfcs.localization.config import PipelineConfig, load_config

    return PipelineConfig() if config_path is None else load_config(config_path)


def _localize_and_record(state, mcap_path, linemap, config, height, log_name, events, truth):
    """Localize the first laser's events as they are written and record the run.

    Every estimate comes right after its scan, whose true pose is then the
    last truth row.
    """
    from lfcs.facade import localize
    from lfcs.io.recording.mcap_writer import mcap_recorder

    s = config.sensor
    with mcap_recorder(mcap_path, linemap, sensor_offset=(s.x, s.y, s.theta), height=height,
                       truth=True) as recorder:
        for est in localize(linemap, events, config, registries=state.registries,
                            keep_detail=True, log_name=log_name):
            recorder.write(est, truth[-1][1:] if truth else None)


@click.command("simulate")
@click.argument("map_path", metavar="MAP", type=click.Path(path_type=Path))
@click.option("--height", type=FiniteFloat(0, 100, unit="m"), required=True,
              help="Laser height above the floor, metres.")
@click.option("--people", type=click.IntRange(0, 5000), default=0, show_default=True,
              help="People walking at once.")
@click.option("--clutter", type=FiniteFloat(0, 100), default=0.0, show_default=True,
              help="Unmapped movable objects per 100 m² of free space.")
@click.option("--route", default="random", show_default=True, metavar="random|still|X,Y;X,Y...",
              help="A random tour, standing still, or waypoints (metres).")
@click.option("--seconds", type=FiniteFloat(0, 1e7, min_open=True, unit="s"), default=60.0,
              show_default=True, help="Duration, seconds.")
@click.option("--seed", type=click.IntRange(0, 2**63 - 1), default=0, show_default=True,
              help="Random seed: the same seed gives the same bytes.")
@click.option("-o", "--output", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="Output log (.jsonl or .jsonl.gz).")
@click.option("--truth", "truth_path", required=True,
              type=click.Path(dir_okay=False, path_type=Path), help="Ground-truth CSV (t,x,y,theta).")
@click.option("--second-height", type=FiniteFloat(0, 100, unit="m"), default=None,
              help="A second laser on the same robot at this height, metres.")
@click.option("--second-log", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="The second laser's log (.jsonl or .jsonl.gz; same odometry and truth).")
@renamed("--fov-deg", "fov", old=("--fov",), type=FiniteFloat(1, 360, unit="deg"), default=180.0,
         show_default=True, help="Field of view, degrees.")
@click.option("--beams", type=click.IntRange(2, 100000), default=361, show_default=True,
              help="Beams per scan, spread over the field of view.")
@click.option("--range-max", type=FiniteFloat(0, 1000, min_open=True, unit="m"), default=80.0,
              show_default=True, help="Sensor maximum range, metres.")
@click.option("--rate", type=FiniteFloat(0, 1000, min_open=True, unit="Hz"), default=4.0,
              show_default=True, help="Scan rate, Hz (scans per second).")
@click.option("--odom-rate", type=FiniteFloat(0, 1000, min_open=True, unit="Hz"), default=20.0,
              show_default=True, help="Odometry message rate, Hz.")
@click.option("--sigma-range", type=FiniteFloat(0, 10, min_open=True, unit="m"), default=0.026,
              show_default=True, help="Range noise std, metres (paper: 26 mm).")
@renamed("--sigma-bearing-deg", "sigma_bearing", old=("--sigma-bearing",),
         type=FiniteFloat(0, 45, unit="deg"), default=0.125, show_default=True,
         help="Bearing noise std, degrees (paper: 0.125).")
@click.option("--scale-error", type=FiniteFloat(-0.5, 0.5), default=0.02, show_default=True,
              help="Odometry's relative translation error (0.02 = 2 %).")
@click.option("--heading-drift", type=FiniteFloat(-1, 1, unit="rad/m"), default=0.01,
              show_default=True, help="Odometry's heading drift, radians per metre driven.")
@click.option("--speed", type=FiniteFloat(0, 5, min_open=True, unit="m/s"), default=0.5,
              show_default=True, help="Robot speed on a route, m/s.")
@click.option("--storey", default=None, metavar="NAME|INDEX",
              help="Building models (IFC): the storey simulated; its spaces are where people "
                   "and the robot walk.")
@mcap_option
@click.option("--config", "config_path", type=click.Path(path_type=Path), default=None,
              help="With --mcap: the pipeline config of the recorded localization "
                   "(default: the defaults).")
@quiet_option
@click.pass_obj
def command(state, map_path, height, people, clutter, route, seconds, seed, out_path, truth_path,
            second_height, second_log, fov, beams, range_max, rate, odom_rate, sigma_range,
            sigma_bearing, scale_error, heading_drift, speed, storey, mcap_path, config_path,
            quiet):
    """Simulate a robot in MAP with clutter and people: a log and its ground truth.

    MAP is a native line map or a floor plan or building model (converted on
    the fly, as ``lfcs audit`` does).  With --mcap, also localize the simulated
    log against MAP at --height (the pipeline of ``lfcs run``, from the true
    start pose) and record it with the truth for Foxglove.
    """
    from dataclasses import replace
    from functools import partial

    from lfcs.cli.audit import load_audit_map
    from lfcs.errors import ConfigError
    from lfcs.io.files.outputs import OutputGuard
    from lfcs.io.trajectories.truth import write_truth_csv
    from lfcs.limits import check_limit
    from lfcs.simulation.scenario import build_scenario

    route = _parse_route(route)
    _check_log_name("-o", out_path)
    _check_second(second_height, second_log)
    if config_path is not None and mcap_path is None:
        raise ConfigError(None, "--config is for the recorded localization: give --mcap FILE too")
    guard = OutputGuard(inputs=[map_path, config_path],
                        outputs={"-o": out_path, "--truth": truth_path, "--second-log": second_log,
                                 "--mcap": mcap_path}).check()
    if mcap_path is not None:
        from lfcs.io.recording.mcap_writer import require_mcap

        require_mcap()
    config = _pipeline_config(config_path) if mcap_path is not None else None
    lasers = 1 if second_log is None else 2
    check_limit(out_path, "sim_scans", lasers * (int(seconds * rate) + 1),
                "--seconds x --rate x lasers")
    laser, odom = _spec(height, fov, beams, range_max, rate, sigma_range, sigma_bearing,
                        odom_rate, scale_error, heading_drift)
    specs = [laser] if lasers == 1 else [laser, replace(laser, height=second_height)]
    linemap = load_audit_map(state, map_path, storey=storey,
                             heights=[spec.height for spec in specs])
    scenario = build_scenario(linemap, seed=seed, seconds=seconds, route=route, people=people,
                              clutter=clutter, lasers=lasers, odometry=odom, speed=speed,
                              source=map_path)
    with guard.staged() as tmp:
        record = None if mcap_path is None else partial(
            _localize_and_record, state, tmp[mcap_path], linemap.at_height(height), config, height,
            str(out_path))
        counts, truth = _write(tmp, out_path, second_log, scenario.streams(specs), record)
        write_truth_csv(tmp[truth_path], truth)
    if not quiet:
        world = scenario.world
        click.echo(f"world: {len(linemap)} map faces, {len(world.clutter_top) // 4} clutter "
                   f"objects, {people} people, {world.free_area:.0f} m² free")
        click.echo(f"wrote {counts[0]} records ({len(truth)} scans) to {out_path} and "
                   f"{truth_path}" + (f", {counts[1]} records to {second_log}"
                                      if second_log is not None else "")
                   + (f"; recorded the run in {mcap_path}" if mcap_path is not None else ""))
    return 0
