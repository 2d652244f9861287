"""``lfcs run``: localize a log against a line map with the EKF pipeline."""

from __future__ import annotations

import math
from pathlib import Path

import click

from .options import ensure_output_dir, height_option, progress_bar, quiet_option


def _parse_pose(text):
    from ..errors import ConfigError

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
@click.option("--out", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="Trajectory CSV (t,x,y,theta, covariance, per-scan statistics).")
@click.option("--png", "png_path", default=None, type=click.Path(dir_okay=False, path_type=Path),
              help="Also draw the trajectory and covariance ellipses over the map.")
@quiet_option
@click.pass_obj
def command(state, map_path, log_path, config_path, height, initial_pose, global_start, out_path,
            png_path, quiet):
    """Localize LOG against MAP: odometry predicts, matched lines correct (EKF)."""
    from ..config import PipelineConfig, load_config, make_log_reader
    from ..errors import InputError
    from ..io.mapjson import read_map
    from ..io.trajectory import trajectory_writer
    from ..pipeline import Pipeline, guarded_events

    pose0 = None if initial_pose is None else _parse_pose(initial_pose)
    if global_start and pose0 is not None:
        from ..errors import ConfigError

        raise ConfigError(None, "--global and --initial-pose exclude each other")
    for out in filter(None, (out_path, png_path)):
        ensure_output_dir(out)
    config = PipelineConfig() if config_path is None else load_config(config_path)
    linemap = read_map(map_path)
    if height is not None:
        linemap = linemap.at_height(height)
    regs = state.registries
    if not (log_path.is_file() or (log_path / "metadata.yaml").is_file()):  # ROS 2 bag dir
        raise InputError(log_path, "no such file" if not log_path.exists() else "not a file")
    reader_name, reader = make_log_reader(config, regs, log_path, source=config_path)
    reader_plugin = regs.log_readers.get(reader_name).plugin or reader_name
    pipeline = Pipeline.from_config(linemap, config, regs, source=config_path,
                                    log_name=str(log_path))
    events = guarded_events(reader.read(log_path), (reader_plugin, reader_name))
    track = []
    with trajectory_writer(out_path) as write, \
            progress_bar("localizing", None, quiet=quiet) as advance:
        for rec in pipeline.run(events, initial_pose=pose0, initial_cov=config.ekf.covariance(),
                                global_start=global_start):
            write(rec)
            if png_path is not None:
                track.append((rec.x, rec.y, rec.cov[:2, :2]))
            advance()
        if png_path is not None:
            _draw(png_path, linemap, track)
    if not quiet:
        _summary(pipeline.stats, out_path, png_path)
        if pipeline.recovery is not None and pipeline.recovery.events:
            kinds = [k for k, _ in pipeline.recovery.events]
            click.echo(f"recovery: lost {kinds.count('lost')} time(s) (widening or global "
                       f"search), recovered {kinds.count('recovered')}, re-localized "
                       f"{kinds.count('relocalized')}")
    return 0


def _summary(st, out_path, png_path):
    click.echo(f"scans read: {st.scans}, odometry messages read: {st.odometry}")
    click.echo(f"mean matched lines: {st.mean_matched:.2f} per scan "
               f"({st.gate_rejected} rejected by the gate), lost scans: {st.lost_scans}")
    if st.skipped_backwards or st.skipped_no_pose or st.nan_beams:
        click.echo(f"skipped: {st.skipped_backwards} event(s) going back in time, "
                   f"{st.skipped_no_pose} scan(s) before any pose; NaN beams: {st.nan_beams}")
    click.echo(f"wrote {out_path}" + (f" and {png_path}" if png_path else ""))


def _draw(png_path, linemap, track, every: int = 25):
    """Trajectory and 3-sigma position ellipses over the map, to PNG (atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.patches import Ellipse

    from ..io.atomic import atomic_outputs

    fig, ax = plt.subplots(figsize=(8, 8), dpi=100)
    try:
        try:
            from ..render import draw_map

            draw_map(ax, linemap, normals=False)
        except ImportError:
            for s, e in zip(linemap.start, linemap.end):
                ax.plot([s[0], e[0]], [s[1], e[1]], color="0.3", lw=1)
        if track:
            xy = np.array([(x, y) for x, y, _ in track])
            ax.plot(xy[:, 0], xy[:, 1], color="black", lw=1.2, label="EKF trajectory")
            for x, y, cov in track[::every]:
                vals, vecs = np.linalg.eigh(cov)
                ang = math.degrees(math.atan2(vecs[1, 1], vecs[0, 1]))
                w, h = 6 * np.sqrt(np.maximum(vals[::-1], 0))
                ax.add_patch(Ellipse((x, y), w, h, angle=ang, fill=False, color="tab:purple", lw=0.6))
            ax.legend(loc="upper right")
        ax.set_aspect("equal")
        ax.autoscale()
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title("lfcs run: trajectory and 3-sigma position ellipses")
        with atomic_outputs(png_path) as (tmp,):
            fig.savefig(tmp, format="png")
    finally:
        plt.close(fig)
