"""``lfcs simulate``: a log and its ground truth from a map with clutter and people.

The world is MAP's faces with their height intervals, ``--clutter`` unmapped
boxes per 100 m² and ``--people`` walkers (:mod:`lfcs.simulation`); the robot
follows ``--route`` with drifting odometry starting at the true start pose
and a laser at ``--height``.  The same ``--seed`` gives the same bytes.
"""

from __future__ import annotations

import math
from pathlib import Path

import click

from lfcs.cli.options import COORDINATE, FiniteFloat, finite_floats, mcap_option, quiet_option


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


def _build(map_path, linemap, route, people, clutter, seconds, seed, laser, odom, speed):
    import numpy as np
    import shapely

    from lfcs.errors import ConfigError, InputError
    from lfcs.simulation.people import Crowd
    from lfcs.simulation.robot import route_poses
    from lfcs.simulation.world import make_world

    world_rng, crowd_rng, robot_rng = (np.random.default_rng(s)
                                       for s in np.random.SeedSequence(seed).spawn(3))
    try:
        world = make_world(linemap, clutter=clutter, rng=world_rng)
        crowd = Crowd(world, people, crowd_rng) if people else None
    except ValueError as exc:
        raise InputError(map_path, f"{exc} (--people {people}, --clutter {clutter})") from None
    if not isinstance(route, str):
        inside = shapely.contains_xy(world.free, *np.asarray(route, float).T)
        if not inside.all():
            bad = route[int(np.argmin(inside))]
            raise ConfigError(None, f"--route: waypoint {bad[0]:g},{bad[1]:g} is not in the "
                                    "map's free space")
    poses = route_poses(world, route, seconds, 1.0 / odom.rate, robot_rng, speed=speed)
    return world, crowd, poses, robot_rng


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
@click.option("--seed", type=click.IntRange(0, 2**63 - 1), default=0, show_default=True)
@click.option("-o", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="Output log (.jsonl or .jsonl.gz).")
@click.option("--truth", "truth_path", required=True,
              type=click.Path(dir_okay=False, path_type=Path), help="Ground-truth CSV (t,x,y,theta).")
@click.option("--fov", type=FiniteFloat(1, 360, unit="deg"), default=180.0, show_default=True)
@click.option("--beams", type=click.IntRange(2, 100000), default=361, show_default=True)
@click.option("--range-max", type=FiniteFloat(0, 1000, min_open=True, unit="m"), default=80.0,
              show_default=True)
@click.option("--rate", type=FiniteFloat(0, 1000, min_open=True, unit="Hz"), default=4.0,
              show_default=True, help="Scan rate.")
@click.option("--odom-rate", type=FiniteFloat(0, 1000, min_open=True, unit="Hz"), default=20.0,
              show_default=True)
@click.option("--sigma-range", type=FiniteFloat(0, 10, unit="m"), default=0.026, show_default=True)
@click.option("--sigma-bearing", type=FiniteFloat(0, 45, unit="deg"), default=0.125,
              show_default=True)
@click.option("--scale-error", type=FiniteFloat(-0.5, 0.5), default=0.02, show_default=True,
              help="Odometry's relative translation error.")
@click.option("--heading-drift", type=FiniteFloat(-1, 1, unit="rad/m"), default=0.01,
              show_default=True, help="Odometry's heading drift per metre.")
@click.option("--speed", type=FiniteFloat(0, 5, min_open=True, unit="m/s"), default=0.5,
              show_default=True, help="Robot speed on a route.")
@mcap_option
@click.option("--config", "config_path", type=click.Path(path_type=Path), default=None,
              help="With --mcap: the pipeline config of the recorded localization "
                   "(default: the defaults).")
@quiet_option
@click.pass_obj
def command(state, map_path, height, people, clutter, route, seconds, seed, out_path, truth_path,
            fov, beams, range_max, rate, odom_rate, sigma_range, sigma_bearing, scale_error,
            heading_drift, speed, mcap_path, config_path, quiet):
    """Simulate a robot in MAP with clutter and people: a log and its ground truth.

    With --mcap, also localize the simulated log against MAP at --height (the
    pipeline of ``lfcs run``, from the true start pose) and record it with the
    truth for Foxglove.
    """
    from lfcs.errors import ConfigError
    from lfcs.io.jsonl_log import write_jsonl_log
    from lfcs.io.mapjson import read_map
    from lfcs.io.outputs import OutputGuard
    from lfcs.io.truth import write_truth_csv
    from lfcs.limits import check_limit
    from lfcs.simulation.robot import simulate_run

    route = _parse_route(route)
    if not out_path.name.endswith((".jsonl", ".jsonl.gz")):
        raise ConfigError(None, f"-o {out_path}: the log must end in .jsonl or .jsonl.gz")
    if config_path is not None and mcap_path is None:
        raise ConfigError(None, "--config is for the recorded localization: give --mcap FILE too")
    guard = OutputGuard(inputs=[map_path, config_path],
                        outputs={"-o": out_path, "--truth": truth_path,
                                 "--mcap": mcap_path}).check()
    if mcap_path is not None:
        from lfcs.io.mcap_writer import require_mcap

        require_mcap()
    config = _pipeline_config(config_path) if mcap_path is not None else None
    check_limit(out_path, "sim_scans", int(seconds * rate) + 1, "--seconds x --rate")
    laser, odom = _spec(height, fov, beams, range_max, rate, sigma_range, sigma_bearing,
                        odom_rate, scale_error, heading_drift)
    linemap = read_map(map_path)
    world, crowd, poses, rng = _build(map_path, linemap, route, people, clutter, seconds, seed,
                                      laser, odom, speed)
    truth = []

    def events():
        for event, row in simulate_run(world, crowd, poses, laser=laser, odometry=odom, rng=rng):
            if row is not None:
                truth.append(row)
            yield event

    with guard.staged() as tmp:
        if mcap_path is None:
            n = write_jsonl_log(tmp[out_path], events())
        else:
            n = _localize_and_record(state, tmp[out_path], tmp[mcap_path], events(), truth,
                                     linemap.at_height(height), config, height)
        write_truth_csv(tmp[truth_path], truth)
    if not quiet:
        click.echo(f"world: {len(linemap)} map faces, {len(world.clutter_top) // 4} clutter "
                   f"objects, {people} people, {world.free_area:.0f} m² free")
        also = f" and {mcap_path}" if mcap_path is not None else ""
        click.echo(f"wrote {n} records ({len(truth)} scans) to {out_path}, {truth_path}{also}")
    return 0


def _pipeline_config(config_path):
    from lfcs.localization.config import PipelineConfig, load_config

    return PipelineConfig() if config_path is None else load_config(config_path)


def _localize_and_record(state, log_path, mcap_path, events, truth, linemap, config, height):
    """Write the log while localizing it and recording the run; returns the records written.

    The pipeline pulls the simulated events through a tap that writes each to
    the log; every estimate comes right after its scan, whose true pose is
    then the last truth row.
    """
    from lfcs.facade import localize
    from lfcs.io.jsonl_log import jsonl_log_writer
    from lfcs.io.mcap_writer import mcap_recorder

    count = [0]
    s = config.sensor
    with jsonl_log_writer(log_path) as write_event, \
            mcap_recorder(mcap_path, linemap, sensor_offset=(s.x, s.y, s.theta), height=height,
                          truth=True) as recorder:
        def tap():
            for event in events:
                write_event(event)
                count[0] += 1
                yield event

        for est in localize(linemap, tap(), config, registries=state.registries,
                            keep_detail=True, log_name=str(log_path)):
            recorder.write(est, truth[-1][1:] if truth else None)
    return count[0]
