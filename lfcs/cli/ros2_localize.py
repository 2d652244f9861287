"""``lfcs ros2 localize``: the EKF line localizer as a ROS 2 node (nav2's AMCL's place).

Subscribes ``/scan``, ``/odom`` (or ``odom -> base_link`` on ``/tf``),
``/initialpose`` and ``/tf_static``; publishes ``/tf`` map -> odom,
``/lfcs/pose``, ``/map`` and ``/lfcs/status`` (:mod:`lfcs.io.ros2`).  The engine
is :func:`lfcs.localize`, ``lfcs run``'s: the same messages in the same order
give the same poses.  SIGINT / SIGTERM end it cleanly, ``--output`` and
``--mcap`` complete.
"""

from __future__ import annotations

import contextlib
import math
from pathlib import Path

import click

from lfcs.cli.options import (FiniteFloat, height_option, mcap_option, quiet_option,
                              remap_option, stop_on_signals)
from lfcs.cli.run import parse_pose

__all__ = ["command"]


@click.command("localize")
@click.option("--map", "map_path", required=True, type=click.Path(path_type=Path),
              help="Line map (lfcs map JSON).")
@height_option
@click.option("--config", "config_path", type=click.Path(path_type=Path), default=None,
              help="Pipeline config (as lfcs run's); default: every default.")
@click.option("--initial-pose", default=None, metavar="X,Y,THETA",
              help="Start pose in the map (metres, radians); default: the first odometry pose.")
@click.option("--global", "global_start", is_flag=True,
              help="No initial pose: re-localize globally from the map first ([recovery]).")
@click.option("-o", "--output", "out_path", default=None,
              type=click.Path(dir_okay=False, path_type=Path),
              help="Also write the trajectory CSV (as lfcs run -o).")
@mcap_option
@click.option("--foxglove", "port", type=click.IntRange(0, 65535), default=None,
              metavar="PORT", help="Serve the --mcap channels live to Foxglove (WebSocket).")
@click.option("--foxglove-host", default="127.0.0.1", show_default=True,
              help="Interface the live view listens on.")
@click.option("--odom-from-tf", is_flag=True, help="Odometry from odom -> base_link on /tf.")
@click.option("--map-resolution", type=FiniteFloat(0.005, 10, unit="m"), default=0.05,
              show_default=True, help="Cell size of the /map occupancy grid, metres.")
@click.option("--max-lag", type=FiniteFloat(0, 60, min_open=True, unit="s"), default=0.5,
              show_default=True, help="A scan queued longer (wall seconds) with a newer one waiting: dropped.")
@click.option("--odom-timeout", type=FiniteFloat(0, 60, min_open=True, unit="s"), default=0.5,
              show_default=True, help="Odometry older than this at a scan (seconds): flagged as a gap.")
@click.option("--time-jump", type=FiniteFloat(0, 1e6, min_open=True, unit="s"), default=5.0,
              show_default=True, help="A scan this many seconds older than the last: restart the run.")
@click.option("--transform-tolerance", type=FiniteFloat(0, 10, unit="s"), default=0.1,
              show_default=True, help="map -> odom is stamped this long (seconds) after its scan.")
@remap_option
@quiet_option
@click.pass_obj
def command(state, map_path, height, config_path, initial_pose, global_start, out_path,
            mcap_path, port, foxglove_host, odom_from_tf, map_resolution, max_lag, odom_timeout,
            time_jump, transform_tolerance, remaps, quiet):
    """Localize live: /scan + /odom in, /tf map->odom and /lfcs/pose out (ROS 2, DDS)."""
    from lfcs.errors import ConfigError
    from lfcs.io.files.outputs import OutputGuard
    from lfcs.io.ros2 import remapped, require_ros2

    require_ros2()
    pose0 = None if initial_pose is None else parse_pose(initial_pose)
    if global_start and pose0 is not None:
        raise ConfigError(None, "--global and --initial-pose exclude each other")
    if mcap_path is not None:
        from lfcs.io.recording.mcap_writer import require_mcap

        require_mcap()
    guard = OutputGuard(inputs=[map_path, config_path],
                        outputs={"-o": out_path, "--mcap": mcap_path}).check()
    names = remapped(remaps)
    linemap, config, grid = _inputs(map_path, height, config_path, map_resolution)
    options = dict(odom_from_tf=odom_from_tf, max_lag=max_lag, odom_timeout=odom_timeout,
                   time_jump=time_jump)
    start = (pose0, None, global_start)
    node = _Node(state, names, linemap, config, config_path, options, transform_tolerance)
    with stop_on_signals(node.live.stop):
        node.start(grid)
        if not quiet:
            click.echo(f"lfcs ros2 localize: ready in ROS 2 domain {node.participant.domain}: "
                       f"{names['/scan']} + {names['/odom'] if not odom_from_tf else names['/tf']}"
                       f" -> {names['/lfcs/pose']}, {names['/tf']} ({names['map']} -> "
                       f"{names['odom']}); Ctrl-C ends", err=True)
        if node.live.wait_first_scan():
            config = node.mount(config)
            with guard.staged() as tmp, _writers(tmp, out_path, mcap_path, port, foxglove_host,
                                                 linemap, config, height) as sinks:
                node.run(config, start, sinks)
    node.close()
    if not quiet:
        _summary(node)
    return 0


def _inputs(map_path, height, config_path, resolution):
    """The map (cut at the height), the config and the /map grid; bad input: one line."""
    from lfcs.errors import InputError
    from lfcs.io.maps.mapjson import read_map
    from lfcs.localization.config import PipelineConfig, load_config
    from lfcs.mapping.grid import rasterize

    config = PipelineConfig() if config_path is None else load_config(config_path)
    linemap = read_map(map_path)
    if height is not None:
        linemap = linemap.at_height(height)
    try:
        grid = rasterize(linemap, resolution=resolution)
    except ValueError as exc:
        raise InputError(map_path, str(exc)) from None
    return linemap, config, grid


class _Node:
    """The DDS side of the command: participant, input, output, counters."""

    def __init__(self, state, names, linemap, config, config_path, options, tolerance):
        from lfcs.io.ros2.dds import Participant
        from lfcs.io.ros2.live import LiveInput
        from lfcs.io.ros2.output import LocalizerOutput
        from lfcs.localization.pipeline import RunStats

        self.state, self.names, self.linemap = state, names, linemap
        self.config, self.config_path = config, config_path
        self.participant = Participant()
        self.output = LocalizerOutput(self.participant, names, transform_tolerance=tolerance)
        self.live = LiveInput(self.participant, names, **options)
        self.stats, self.processed, self.mount_source = RunStats(), 0, "config"

    def start(self, grid) -> None:
        """Warm the compiled kernels up, then publish the map (clients wait for it)."""
        _warm_up(self.linemap, self.config, self.state.registries)
        self.output.publish_map(grid)

    def mount(self, config):
        """The config with the laser mounting of /tf_static, when it gives one."""
        pose = self.live.mounting(self.names["base_link"])
        if pose is None:
            return config
        self.mount_source = "tf_static"
        sensor = config.sensor.model_copy(update=dict(zip(("x", "y", "theta"), pose)))
        return config.model_copy(update={"sensor": sensor})

    def run(self, config, start, sinks) -> None:
        """Localize run after run (a new one at /initialpose or a jump back in time)."""
        from lfcs.facade import localize

        restart, (pose, cov, global_start) = None, start
        s = config.sensor
        extra = {"sensor_offset": [s.x, s.y, s.theta], "sensor_offset_from": self.mount_source}
        while not self.live.stopped:
            for est in localize(self.linemap, self.live.events(restart), config,
                                registries=self.state.registries, initial_pose=pose,
                                initial_cov=cov, global_start=global_start, stats=self.stats,
                                config_source=self.config_path, log_name="/scan",
                                keep_detail=True):
                self.processed += 1
                extra["lost_scans"] = self.stats.lost_scans
                self.output.publish(est, _status(est, self.live.status(), extra))
                sinks(est)
            restart = self.live.ended
            if restart is None or restart.kind == "stop":
                return
            if restart.kind == "initialpose":
                pose, cov, global_start = restart.pose, restart.cov, False
            else:
                pose, cov, global_start = start

    def close(self) -> None:
        self.participant.close()


def _status(est, counts, extra):
    from lfcs.io.ros2.output import status_document

    return status_document(est, counts, extra)


def _warm_up(linemap, config, registries) -> None:
    """Synthetic scans of the map through the pipeline: the compiled kernels load before the
    first real scan (else the first scans wait seconds, and are dropped as behind).

    In front of the longest walls, 1 m off their faces: whole scans (several lines) and
    narrow ones (one line), so that the one-line code paths load too.
    """
    import numpy as np

    from lfcs.facade import localize
    from lfcs.scans.scan import LaserScan, OdometryEvent, ScanEvent
    from lfcs.simulation.raycast import cast_rays

    events, step = [], math.radians(1.0)
    for k in np.argsort(-linemap.lengths)[:4]:
        mid = 0.5 * (linemap.start[k] + linemap.end[k]) + linemap.normal[k]
        facing = math.atan2(-linemap.normal[k][1], -linemap.normal[k][0])
        for half in (math.pi / 2, math.radians(12)):
            angles = np.arange(-half, half + 0.5 * step, step)
            ranges = cast_rays(mid, facing + angles, linemap.start, linemap.end,
                               np.zeros((0, 2)), np.zeros(0))
            ranges = np.where(np.isfinite(ranges), np.minimum(ranges, 30.0), 0.0)
            pose = (float(mid[0]), float(mid[1]), facing)
            t = float(len(events))
            events += [OdometryEvent(t, pose),
                       ScanEvent(t, LaserScan(ranges, -half, step, 0.0, 30.0, t))]
    pose0 = events[0].pose if events else None
    for _ in localize(linemap, events, config, registries=registries, initial_pose=pose0):
        pass


@contextlib.contextmanager
def _writers(tmp, out_path, mcap_path, port, host, linemap, config, height):
    """Yield ``sink(estimate)``: the trajectory CSV, the recording, the live view."""
    from lfcs.io.trajectories.trajectory import trajectory_writer

    with contextlib.ExitStack() as stack:
        calls = []
        if out_path is not None:
            calls.append(stack.enter_context(trajectory_writer(tmp[out_path])))
        if mcap_path is not None or port is not None:
            recorder = stack.enter_context(_recorder(tmp, mcap_path, port, host, linemap,
                                                     config, height))
            calls.append(recorder.write)

        def sink(est):
            for call in calls:
                call(est)

        yield sink


@contextlib.contextmanager
def _recorder(tmp, mcap_path, port, host, linemap, config, height):
    """A :class:`McapRecorder` writing the --mcap file, the --foxglove view, or both."""
    from lfcs import __version__
    from lfcs.io.recording.foxglove_live import LiveView, Tee
    from lfcs.io.recording.mcap_file import McapFile
    from lfcs.io.recording.mcap_writer import McapRecorder

    with contextlib.ExitStack() as stack:
        writers = []
        if mcap_path is not None:
            fh = stack.enter_context(open(tmp[mcap_path], "wb"))
            writers.append(McapFile(fh, library=f"lfcs {__version__}"))
        if port is not None:
            view = LiveView(port, host)
            stack.callback(view.finish)
            click.echo(f"lfcs ros2 localize: Foxglove live view on ws://{host}:{view.port}",
                       err=True)
            writers.append(view)
        writer = writers[0] if len(writers) == 1 else Tee(*writers)
        s = config.sensor
        recorder = McapRecorder(writer, linemap, sensor_offset=(s.x, s.y, s.theta),
                                height=height)
        yield recorder
        recorder.finish()
        if mcap_path is not None:
            writers[0].finish()


def _summary(node) -> None:
    c, st = node.live.counts, node.stats
    click.echo(f"scans received: {c['scans_received']}, localized: {node.processed}, dropped: "
               f"{c['dropped_old']} older than the last, {c['dropped_behind']} behind, "
               f"{c['rejected']} malformed; odometry messages: {c['odom_received']}, gaps: "
               f"{c['odom_gaps']}; lost scans: {st.lost_scans}; restarts: "
               f"{c['time_resets']} (time), {c['initial_poses']} (/initialpose)", err=True)
