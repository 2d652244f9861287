"""``lfcs fit-motion``: odometry noise coefficients by maximum likelihood.

LOG supplies the odometry (the pose attached to each scan); ``--poses`` the
known poses of some of its scans (a corrected log or a trajectory CSV,
paired as in ``lfcs build-map``).  Prints the mean consecutive-pose NEES of
the current default model and of the fitted one with its 95 % band, and
writes the fitted ``[motion]`` section as a pipeline-config snippet.
"""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from lfcs.cli.options import input_path, pose_pairing_options


def _snippet(params, source) -> str:
    from lfcs.localization.motion.odometry import NOISE_COEFFICIENTS

    lines = [f"# lfcs fit-motion: maximum-likelihood odometry noise from {source}",
             "[motion]", 'name = "odometry"', "", "[motion.params]"]
    fitted = (*NOISE_COEFFICIENTS, "scale", "drift")      # the gross-error terms keep defaults
    lines += [f"{k} = {getattr(params, k)!r}" for k in fitted]
    return "\n".join(lines) + "\n"


@click.command("fit-motion")
@input_path("log")
@click.option("--poses", "poses_path", required=True,
              type=click.Path(dir_okay=False, path_type=Path),
              help="Known poses: a corrected log of the same scans or a trajectory CSV.")
@pose_pairing_options
@click.option("--no-bias", is_flag=True, help="Keep scale = 1 and drift = 0 (noise only).")
@click.option("--config", "config_path", type=click.Path(path_type=Path), default=None,
              help="Pipeline config (log reader; its motion model is the 'before').")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write the fitted [motion] section (TOML snippet).")
@click.pass_obj
def command(state, log, poses_path, match, poses_offset, tolerance, no_bias, config_path,
            output):
    """Fit the odometry model's noise to LOG's odometry and known POSES."""
    from lfcs.localization.config import PipelineConfig, build_components, load_config
    from lfcs.errors import InputError
    from lfcs.io.files.atomic import atomic_write_text
    from lfcs.localization.motion.fit import (consecutive_nees, fit_odometry, nees_band,
                                              pairing_problem, pose_pairs)
    from lfcs.localization.motion.odometry import OdometryModel
    from lfcs.cli.posed_logs import read_scans, scan_poses
    from lfcs.io.files.outputs import OutputGuard

    guard = OutputGuard(inputs=[log, poses_path, config_path], outputs={"-o": output}).check()
    config = PipelineConfig() if config_path is None else load_config(config_path)
    _, scans = read_scans(state, config, log, config_path)
    keep = [k for k, ev in enumerate(scans) if ev.odom_pose is not None]
    scans = [scans[k] for k in keep]
    if len(scans) < 2:
        raise InputError(log, "fewer than two scans with odometry")
    truth = scan_poses(state, config, scans, poses_path, match, poses_offset, tolerance,
                       config_path)
    t = np.array([ev.t for ev in scans])
    odom = np.array([ev.odom_pose for ev in scans], float)
    pairs = pose_pairs(np.isfinite(truth).all(axis=1))
    problem = pairing_problem(t, odom, truth, pairs)
    if problem is not None:
        raise InputError(poses_path, problem)
    before_model = build_components(config, state.registries, source=config_path).motion
    before = consecutive_nees(before_model.obj, t, odom, truth, pairs)
    fit = fit_odometry(t, odom, truth, pairs, fit_bias=not no_bias)
    after = consecutive_nees(OdometryModel(fit.params), t, odom, truth, pairs)
    lo, hi = nees_band(len(pairs.i))
    click.echo(f"{len(pairs.i)} consecutive known-pose pairs over {len(scans)} scans")
    click.echo(f"mean NEES before ({before_model.name}): {np.mean(before):.2f}, "
               f"after (odometry, fitted): {np.mean(after):.2f}; "
               f"95% band of the mean: [{lo:.2f}, {hi:.2f}]")
    click.echo(f"median NEES before {np.median(before):.2f}, after {np.median(after):.2f} "
               f"(chi-square(3) median 2.37)")
    if not fit.converged:
        click.echo("the fit stopped at its iteration cap: the best parameters found are shown")
    text = _snippet(fit.params, poses_path)
    click.echo(text, nl=False)
    if output is not None:
        with guard.staged() as tmp:
            atomic_write_text(tmp[output], text)
    return 0
