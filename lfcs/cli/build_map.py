"""``lfcs build-map``: a line map from the scans of a log taken at known poses.

Poses: by default the ones the log stores with its scans (a corrected
CARMEN log's FLASER poses); ``--poses`` takes them from a trajectory CSV
(``lfcs run --out``) or from another log of the same scans, paired by time
(``--poses-offset`` puts the pose clock on the log's) or by identical ranges
(``--match ranges``; ``auto``, the default, takes whichever pairs more scans).
``--refine N --log RAW`` then localizes every scan of RAW against the map and
rebuilds it from those poses, N times (keeping the previous faces where the
track was lost, stopping when more than ``--max-lost`` of the scans are lost);
RAW's odometry is put in the map frame by the RAW scan whose ranges equal the
first posed scan's.  It prints how the scans were paired and the coverage of
the log by the map (:mod:`lfcs.localization.scan_coverage`), which the
map's meta keeps, and warns when coverage is below 60 %.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import click
import numpy as np

from lfcs.cli.options import (FiniteFloat, input_path, output_option, pose_pairing_options,
                              quiet_option)
from lfcs.cli.posed_logs import pair_poses, read_scans

#: Coverage below this fraction is warned about.
LOW_COVERAGE = 0.6


@click.command("build-map")
@input_path("log")
@click.option("--poses", "poses_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Poses: a trajectory CSV or another log of the same scans "
                                 "(default: the poses stored with LOG's scans).")
@pose_pairing_options
@click.option("--refine", type=click.IntRange(0, 20), default=0, show_default=True,
              help="Localize --log against the map and rebuild it, N times.")
@click.option("--log", "raw_path", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="The raw log to localize with --refine.")
@click.option("--log-offset", type=FiniteFloat(-1e10, 1e10, unit="s"), default=0.0,
              show_default=True, metavar="S",
              help="Seconds added to LOG's stamps to put them on RAW's clock (used to find "
                   "the first posed scan in RAW when no RAW scan has identical ranges).")
@click.option("--keyframe", type=(FiniteFloat(0, 100, unit="m"), FiniteFloat(0, 7, unit="rad")),
              default=(0.1, 0.05), show_default=True,
              metavar="M RAD", help="With --refine: map from the raw scans that moved this far (metres, radians).")
@click.option("--pose-sigma", type=(FiniteFloat(0, 10, unit="m"), FiniteFloat(0, 3.2, unit="rad")),
              default=None, metavar="M RAD",
              help="Error of the poses the scans are placed with (added to every face's "
                   "covariance); default: lfcs.localization.mapbuild.build.MapBuildParams'.")
@click.option("--support", type=(FiniteFloat(0, 1000, unit="m"), FiniteFloat(0, 3.2, unit="rad")),
              default=None, metavar="M RAD",
              help="Keep a face seen from sensor positions spanning M metres or from "
                   "directions spanning RAD radians; default: MapBuildParams' (0.25 m, 0.17 rad).")
@click.option("--max-lost", type=FiniteFloat(0, 1), default=0.05, show_default=True,
              metavar="FRACTION",
              help="With --refine: stop (keeping the map) when more of RAW's scans are lost.")
@click.option("--config", "config_path", type=click.Path(path_type=Path), default=None,
              help="Pipeline config: filters, extractor, sensor and the --refine run.")
@output_option(help="Output map JSON (lfcs-map).")
@click.option("--png", "png_path", default=None, type=click.Path(dir_okay=False, path_type=Path),
              help="Also draw the map (with the trajectory when refined).")
@quiet_option
@click.pass_obj
def command(state, log, poses_path, match, poses_offset, tolerance, refine, raw_path, log_offset,
            keyframe, pose_sigma, support, max_lost, config_path, output, png_path, quiet):
    """A line map from LOG's scans at known poses (see lfcs.localization.mapbuild.build)."""
    from lfcs.errors import InputError
    from lfcs.localization.config import PipelineConfig, load_config

    guard = _check_paths(log, poses_path, raw_path, config_path, output, png_path, refine)
    params = _params(pose_sigma, support)
    config = PipelineConfig() if config_path is None else load_config(config_path)
    _, scans = read_scans(state, config, log, config_path)
    poses, how = pair_poses(state, config, scans, poses_path, match, poses_offset, tolerance,
                            config_path)
    _say(quiet, f"poses: {how}", err=False)
    linemap, comps = _first_map(state, config, config_path, scans, poses, log, params)
    ok = np.flatnonzero(np.isfinite(poses).all(axis=1))
    covered, track = ([scans[i].scan for i in ok], poses[ok]), None
    if refine:
        linemap, track, refined = _refine(state, config, config_path, comps, scans, poses,
                                          raw_path, linemap, refine, keyframe, quiet,
                                          log_offset, tolerance, params, max_lost)
        covered = refined or covered
    if not len(linemap):
        raise InputError(log, "no wall face was seen from places far enough apart "
                              "(--support) and long enough")
    linemap = _with_coverage(linemap, *covered, config, quiet)
    _write(guard, linemap, output, png_path, track)
    _say(quiet, f"{len(linemap)} faces, {linemap.lengths.sum():.1f} m of wall; wrote {output}"
         + (f" and {png_path}" if png_path else ""), err=False)
    return 0


def _say(quiet, text, err=True):
    """Progress on stderr, results (``err=False``) on stdout; nothing with ``-q``."""
    if not quiet:
        click.echo(text, err=err)


def _check_paths(log, poses_path, raw_path, config_path, output, png_path, refine):
    """The one output guard: no output may be an input; both are written together."""
    from lfcs.errors import ConfigError
    from lfcs.io.files.outputs import OutputGuard

    if refine and raw_path is None:
        raise ConfigError(None, "--refine needs --log RAW (the raw log to localize)")
    return OutputGuard(inputs=[log, poses_path, raw_path, config_path],
                       outputs={"-o": output, "--png": png_path}).check()


def _params(pose_sigma, support):
    from pydantic import ValidationError

    from lfcs.errors import ConfigError
    from lfcs.localization.mapbuild.build import MapBuildParams

    given = {}
    if pose_sigma is not None:
        given.update(pose_sigma_xy=pose_sigma[0], pose_sigma_theta=pose_sigma[1])
    if support is not None:
        given.update(min_baseline=support[0], min_view_angle=support[1])
    try:
        return MapBuildParams(**given)
    except ValidationError:
        bad = "--pose-sigma" if pose_sigma is not None and min(pose_sigma) < 0 else "--support"
        raise ConfigError(None, f"{bad}: expected two finite numbers >= 0 (metres, "
                                f"radians)") from None


def _first_map(state, config, config_path, scans, poses, log, params):
    from lfcs.localization.config import build_components
    from lfcs.localization.mapbuild.build import build_line_map
    from lfcs.localization.mapbuild.logmap import extract_scans

    comps = build_components(config, state.registries, source=config_path)
    ok = np.flatnonzero(np.isfinite(poses).all(axis=1))
    lines = extract_scans([scans[i].scan for i in ok], [f.obj for f in comps.filters],
                          comps.extractor.obj)
    s = config.sensor
    meta = {"source": str(log), "built_from": "scans", "scans": int(len(ok))}
    linemap = build_line_map(((scans[i].t, ln, poses[i]) for i, ln in zip(ok, lines)),
                             params, offset=(s.x, s.y, s.theta), meta=meta)
    return linemap, comps


def _with_coverage(linemap, scans, robot_poses, config, quiet):
    """``linemap`` with the coverage of ``scans`` (at ``robot_poses``) in its meta; says it."""
    from lfcs.localization.ekf import sensor_pose
    from lfcs.localization.scan_coverage import scan_coverage
    from lfcs.noise import PolarNoise

    s = config.sensor
    noise = PolarNoise(sigma_range=s.sigma_range, sigma_bearing=s.sigma_bearing)
    sensor = np.array([sensor_pose(p, (s.x, s.y, s.theta))[0] for p in robot_poses]).reshape(-1, 3)
    cov = scan_coverage(scans, sensor, linemap, noise, n_sigma=3.0)
    if not cov.points:
        return linemap
    _say(quiet, f"coverage: {100 * cov.overall:.1f} % of {cov.points} scan points within "
                f"3 sigma of a face (per-scan median {100 * cov.scan_median:.1f} %, "
                f"{len(scans)} scans)", err=False)
    if cov.overall < LOW_COVERAGE:
        warnings.warn(f"only {100 * cov.overall:.1f} % of the scan points lie on the map "
                      f"(< {100 * LOW_COVERAGE:.0f} %): walls are missing or the poses do not "
                      "fit the scans (check how they were paired)")
    return linemap.with_meta(coverage={"points": round(cov.overall, 4),
                                       "scan_median": round(cov.scan_median, 4),
                                       "n_points": cov.points, "n_scans": len(scans),
                                       "n_sigma": 3.0})


def _anchor(scans, ok, raw_scans, log_offset, tolerance, raw_path):
    """``(k, j, how)``: the first posed LOG scan ``k`` found in RAW as scan ``j``."""
    from lfcs.errors import InputError
    from lfcs.localization.mapbuild.posematch import match_by_ranges, match_by_time, ranges_key

    raw_keys = [ranges_key(ev.scan.ranges) for ev in raw_scans]
    anchor = match_by_ranges([ranges_key(scans[i].scan.ranges) for i in ok], raw_keys)
    how = "identical ranges"
    if not np.any(anchor >= 0):     # no identical scan: pair by time on RAW's clock
        anchor = match_by_time([scans[i].t + log_offset for i in ok],
                               [ev.t for ev in raw_scans], 0.0, tolerance)
        how = f"time (--log-offset {log_offset:g} s)"
    found = np.flatnonzero(anchor >= 0)
    if not found.size or raw_scans[anchor[found[0]]].odom_pose is None:
        raise InputError(raw_path, "no scan with odometry has the ranges (or, with "
                                   "--log-offset, the time) of a posed LOG scan")
    how = f"{found.size} of {len(ok)} posed scans found in {Path(raw_path).name} by {how}"
    return ok[found[0]], anchor[found[0]], how


def _refine(state, config, config_path, comps, scans, poses, raw_path, linemap, n, keyframe,
            quiet, log_offset, tolerance, params, max_lost):
    from lfcs.localization.mapbuild.logmap import extract_scans, odometry_to_map, refine_map
    from lfcs.localization.pipeline import Pipeline
    from lfcs.localization.se2 import compose

    events, raw_scans = read_scans(state, config, raw_path, config_path)
    ok = np.flatnonzero(np.isfinite(poses).all(axis=1))
    k, j, how = _anchor(scans, ok, raw_scans, log_offset, tolerance, raw_path)
    _say(quiet, f"refine: {how}")
    T = odometry_to_map(poses[k], raw_scans[j].odom_pose)
    first_odom = next(ev.odom_pose for ev in raw_scans if ev.odom_pose is not None)
    lines = extract_scans([ev.scan for ev in raw_scans], [f.obj for f in comps.filters],
                          comps.extractor.obj)
    s = config.sensor
    # a map is built from the tracking filter's one continuous trajectory (lost scans are
    # skipped): a widened gate admits wrong lines and a global jump (a repeating corridor)
    # smears walls across the map, so recovery stays off while mapping
    mapping = config.model_copy(update={"recovery": config.recovery.model_copy(
        update={"enabled": False})})

    def make(m):
        return Pipeline.from_config(m, mapping, state.registries, source=config_path,
                                    log_name=str(raw_path))

    meta = {"source": str(raw_path), "built_from": "refined", "refine": int(n)}
    linemap, loc, steps = refine_map(
        linemap, make, events, lines, compose(T, first_odom), n, params=params,
        offset=(s.x, s.y, s.theta), min_translation=keyframe[0], min_rotation=keyframe[1],
        meta=meta, on_iteration=lambda step: _report(step, quiet, max_lost),
        initial_cov=config.ekf.covariance(), max_lost=max_lost)
    if steps[-1].stopped:           # the map kept is the previous one: so are its poses
        if len(steps) == 1:
            return linemap, None, None
        loc = steps[-2].localized
    tracked = np.flatnonzero(~loc.lost)
    index = np.searchsorted([ev.t for ev in raw_scans], loc.t[tracked])
    return linemap, loc.poses, ([raw_scans[i].scan for i in index], loc.poses[tracked])


def _report(step, quiet, max_lost):
    lost = int(step.localized.lost.sum())
    _say(quiet, f"refine {step.iteration + 1}: {lost} of {len(step.localized.t)} scans lost, "
                f"{len(step.linemap)} faces" + (f" ({step.kept} kept from the previous map where "
                                               "the track was lost)" if step.kept else ""))
    if step.stopped:
        warnings.warn(f"refine {step.iteration + 1}: {100 * step.lost:.1f} % of the scans lost "
                      f"(> {100 * max_lost:g} %, --max-lost): stopped, kept the map of "
                      + ("the previous iteration" if step.iteration else "LOG's poses"))

def _write(guard, linemap, output, png_path, track):
    from lfcs.io.figures.maps import write_map_track_png
    from lfcs.io.maps.mapjson import dumps_map

    with guard.staged() as tmp:
        Path(tmp[output]).write_text(dumps_map(linemap), encoding="utf-8")
        if png_path is not None:
            write_map_track_png(tmp[png_path], linemap, track)
