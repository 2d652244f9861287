"""``lfcs run``: localize a log against a line map with the EKF pipeline."""

from __future__ import annotations

import contextlib
import math
from collections import Counter
from pathlib import Path

import click

from lfcs.cli.options import (height_option, mcap_option, progress_bar, quiet_option,
                              renamed, scan_total)


def parse_pose(text):
    from lfcs.errors import ConfigError

    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ConfigError(None, f"--initial-pose: expected X,Y,THETA (metres, metres, radians), "
                                f"got {text!r}")
    return values


@click.command("run")
@click.option("--map", "map_path", required=True, type=click.Path(path_type=Path),
              help="Line map (lfcs map JSON).")
@click.option("--log", "log_path", required=True, type=click.Path(path_type=Path),
              help="Log with scans and odometry (reader chosen by [log] reader or suffix).")
@click.option("--config", "config_path", type=click.Path(path_type=Path), default=None,
              help="Pipeline config (TOML, YAML or JSON); default: maps/pipeline.toml's defaults.")
@height_option
@click.option("--initial-pose", default=None, metavar="X,Y,THETA",
              help="Start pose in the map (metres, radians); default: the log's first odometry pose.")
@click.option("--global", "global_start", is_flag=True,
              help="No initial pose: re-localize globally from the map first ([recovery]).")
@renamed("-o", "--output", "out_path", old=("--out",), required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="Trajectory: CSV (t,x,y,theta, covariance, per-scan statistics), or TUM "
                   "(t x y z qx qy qz qw, tracked rows only, what evo reads) when it ends .tum.")
@click.option("--png", "png_path", default=None, type=click.Path(dir_okay=False, path_type=Path),
              help="Also draw the trajectory and covariance ellipses over the map.")
@mcap_option
@click.option("--truth", "truth_path", default=None, type=click.Path(dir_okay=False, path_type=Path),
              help="True poses (CSV t,x,y,theta, e.g. simulate's) for the --mcap recording.")
@quiet_option
@click.pass_obj
def command(state, map_path, log_path, config_path, height, initial_pose, global_start, out_path,
            png_path, mcap_path, truth_path, quiet):
    """Localize LOG against MAP: odometry predicts, matched lines correct (EKF)."""
    from lfcs.errors import ConfigError, InputError
    from lfcs.facade import localize
    from lfcs.io.figures.runs import write_trajectory_png
    from lfcs.io.maps.mapjson import read_map
    from lfcs.io.trajectories.trajectory import trajectory_writer
    from lfcs.localization.config import PipelineConfig, load_config, open_log
    from lfcs.localization.pipeline import RunStats

    pose0 = None if initial_pose is None else parse_pose(initial_pose)
    if global_start and pose0 is not None:
        raise ConfigError(None, "--global and --initial-pose exclude each other")
    from lfcs.io.files.outputs import OutputGuard

    if truth_path is not None and mcap_path is None:
        raise ConfigError(None, "--truth is for the recording: give --mcap FILE too")
    guard = OutputGuard(inputs=[map_path, log_path, config_path, truth_path],
                        outputs={"-o": out_path, "--png": png_path,
                                 "--mcap": mcap_path}).check()
    truth = _truth(truth_path, mcap_path)
    config = PipelineConfig() if config_path is None else load_config(config_path)
    linemap = read_map(map_path)
    if height is not None:
        linemap = linemap.at_height(height)
    regs = state.registries
    if not (log_path.is_file() or (log_path / "metadata.yaml").is_file()):  # ROS 2 bag dir
        raise InputError(log_path, "no such file" if not log_path.exists() else "not a file")
    events = open_log(config, regs, log_path, source=config_path)
    stats, track, statuses = RunStats(), [], Counter()
    estimates = localize(linemap, events, config, registries=regs, initial_pose=pose0,
                         global_start=global_start, stats=stats, config_source=config_path,
                         log_name=str(log_path), keep_detail=mcap_path is not None)
    with guard.staged() as tmp, trajectory_writer(tmp[out_path]) as write, \
            _recording(tmp, mcap_path, linemap, config, height, truth) as record, \
            progress_bar("localizing", scan_total(log_path, quiet), quiet=quiet,
                         unit="scans") as advance:
        for rec in estimates:
            write(rec)
            statuses[rec.status] += 1
            if record is not None:
                record(rec, None if truth is None else truth(rec.t))
            if png_path is not None:
                track.append((rec.x, rec.y, rec.cov[:2, :2]))
            advance()
        if not stats.scans:  # garbage read as a log of comments: say so, write nothing
            raise InputError(log_path, "contains no laser scans")
        if png_path is not None:
            write_trajectory_png(tmp[png_path], linemap, track)
    if not quiet:
        _summary(stats, statuses, out_path, png_path, mcap_path)
        kinds = [k for k, _ in stats.recovery_events]
        if kinds:
            click.echo(f"recovery: lost {kinds.count('lost')} time(s) (widening or global "
                       f"search), recovered {kinds.count('recovered')}, re-localized "
                       f"{kinds.count('relocalized')}")
    return 0


def _truth(truth_path, mcap_path):
    """``truth(t) -> (x, y, theta) or None`` from the --truth CSV; checks the mcap extra."""
    if mcap_path is None:
        return None
    from lfcs.io.recording.mcap_writer import require_mcap

    require_mcap()
    if truth_path is None:
        return None
    from lfcs.io.trajectories.truth import read_truth
    from lfcs.localization.timing import pose_at

    times, poses = read_truth(truth_path)
    times = times.tolist()
    return lambda t: pose_at(times, poses, t, tolerance=1e-3)


@contextlib.contextmanager
def _recording(tmp, mcap_path, linemap, config, height, truth):
    """Yield ``record(estimate, truth_pose)`` writing the --mcap file, or ``None``."""
    if mcap_path is None:
        yield None
        return
    from lfcs.io.recording.mcap_writer import mcap_recorder

    s = config.sensor
    with mcap_recorder(tmp[mcap_path], linemap, sensor_offset=(s.x, s.y, s.theta), height=height,
                       truth=truth is not None) as recorder:
        yield recorder.write


def _summary(st, statuses, out_path, png_path, mcap_path=None):
    click.echo(f"scans read: {st.scans}, odometry messages read: {st.odometry}")
    unconfirmed = statuses["unconfirmed"]
    click.echo(f"mean matched lines: {st.mean_matched:.2f} per scan "
               f"({st.gate_rejected} rejected by the gate), lost scans: {statuses['lost']}"
               + (f", unconfirmed: {unconfirmed} (before --global confirmed a pose; "
                  "status column)" if unconfirmed else ""))
    if st.skipped_backwards or st.skipped_no_pose or st.nan_beams:
        click.echo(f"skipped: {st.skipped_backwards} event(s) going back in time, "
                   f"{st.skipped_no_pose} scan(s) before any pose; NaN beams: {st.nan_beams}")
    extra = [str(p) for p in (png_path, mcap_path) if p is not None]
    click.echo(f"wrote {out_path}" + "".join(f" and {p}" for p in extra))


