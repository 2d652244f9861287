"""``lfcs ros2``: lfcs beside ROS 2 robots over Cyclone DDS (extra ``lfcs[ros2]``).

``lfcs ros2 localize`` is a localization node (:mod:`lfcs.cli.ros2_localize`);
``lfcs ros2 play`` publishes a log as ``/scan``, ``/odom``, ``/tf`` and ``/clock``.
Both speak ROS 2's wire format with no ROS install (:mod:`lfcs.io.ros2`), in the
domain ``ROS_DOMAIN_ID`` with the Cyclone configuration ``CYCLONEDDS_URI``;
docs/ros2.md.
"""

from __future__ import annotations

from pathlib import Path

import click

from lfcs.cli.options import (FiniteFloat, finite_floats, input_path, quiet_option,
                              remap_option, stop_on_signals)

__all__ = ["command"]

@click.group("ros2")
def command():
    """Run lfcs as a ROS 2 node over Cyclone DDS, or play a log to one (lfcs[ros2])."""


def _events(state, log_path: Path, config_path, start, duration):
    """Open the log with the reader ``lfcs run`` would use, windowed."""
    from lfcs.errors import InputError
    from lfcs.io.ros2.player import window
    from lfcs.localization.config import PipelineConfig, load_config, open_log

    if not (log_path.is_file() or (log_path / "metadata.yaml").is_file()):
        raise InputError(log_path, "no such file" if not log_path.exists() else "not a file")
    config = PipelineConfig() if config_path is None else load_config(config_path)
    return window(open_log(config, state.registries, log_path, source=config_path), start,
                  duration)


@command.command("play")
@input_path("log_path", metavar="LOG")
@click.option("--config", "config_path", type=click.Path(path_type=Path), default=None,
              help="Pipeline config whose [log] reader and parameters read LOG.")
@click.option("--rate", type=FiniteFloat(0, 1e6), default=1.0, show_default=True,
              help="Times real time; 0: as fast as possible.")
@click.option("--start", type=FiniteFloat(0, 1e9, unit="s"), default=0.0,
              help="Skip the first S seconds of the log.")
@click.option("--duration", type=FiniteFloat(0, 1e9, min_open=True, unit="s"), default=None,
              help="Play S seconds of the log (default: to its end).")
@click.option("--loop", is_flag=True, help="Play again from the start until interrupted.")
@click.option("--wait", type=FiniteFloat(0, 3600, unit="s"), default=2.0, show_default=True,
              help="Before playing, wait up to S seconds for a /scan and an /odom reader.")
@click.option("--reliable", is_flag=True, help="Scans reliable (default: best effort).")
@click.option("--laser-mount", default=None, metavar="X,Y,THETA",
              help="Publish base_link -> laser on /tf_static (metres, radians).")
@remap_option
@quiet_option
@click.pass_obj
def play(state, log_path, config_path, rate, start, duration, loop, wait, reliable,
         laser_mount, remaps, quiet):
    """Publish LOG as ROS 2 /scan, /odom, /tf and /clock, with its stamps."""
    from lfcs.io.ros2 import remapped, require_ros2

    require_ros2()
    from lfcs.io.ros2.dds import Participant
    from lfcs.io.ros2.player import LogPlayer

    names = remapped(remaps)
    mount = None if laser_mount is None else finite_floats(laser_mount, "--laser-mount",
                                                           count=3)
    events = _events(state, log_path, config_path, start, duration)  # bad input: before DDS
    participant = Participant()
    player = LogPlayer(participant, names, reliable_scans=reliable, mounting=mount)
    stopped = []
    with stop_on_signals(lambda: stopped.append(True)):
        player.wait_for_subscribers(wait, stopped=lambda: bool(stopped))
        while player.play(events, rate, stopped=lambda: bool(stopped)) and loop:
            events = _events(state, log_path, config_path, start, duration)
    participant.close()
    if not quiet:
        p = player.published
        click.echo(f"published {p['scans']} scans and {p['odometry']} odometry messages"
                   + (" (interrupted)" if stopped else ""), err=True)
    return 0


def _add_localize() -> None:
    from lfcs.cli.ros2_localize import command as localize

    command.add_command(localize)


_add_localize()
