"""``lfcs evaluate``: score a trajectory on benchmark relations or against a truth trajectory."""

from __future__ import annotations

import math
from pathlib import Path

import click
import numpy as np

from lfcs.cli.options import FiniteFloat, input_path, provenance


def _relation_scores(t, poses, rel_path, tolerance):
    from lfcs.io.results.evaluation_json import RelationScores
    from lfcs.io.trajectories.relations import read_relations
    from lfcs.localization.evaluation import relation_errors, summarize

    rel = read_relations(rel_path)
    err = relation_errors(t, poses, rel.t1, rel.t2, rel.pose, tolerance)
    tr, rot = summarize(err.trans), summarize(np.degrees(err.rot))
    used = int(err.used.sum())

    def val(x):
        return None if not used or not math.isfinite(x) else x

    scores = RelationScores(used=used, missing=int(len(err.used) - used),
                            trans_mean=val(tr["mean"]), trans_std=val(tr["std"]),
                            trans_max=val(tr["max"]), rot_mean_deg=val(rot["mean"]),
                            rot_std_deg=val(rot["std"]), rot_max_deg=val(rot["max"]))
    return scores, err


def _truth_scores(t, poses, truth_path, tolerance):
    from lfcs.errors import InputError
    from lfcs.io.results.evaluation_json import AbsoluteScores, RelativeScores
    from lfcs.io.trajectories.truth import read_truth
    from lfcs.localization.evaluation import absolute_errors, relative_errors, summarize
    from lfcs.localization.mapbuild.posematch import match_by_time

    tt, tp = read_truth(truth_path)
    idx = match_by_time(t, tt, 0.0, tolerance)
    ok = np.flatnonzero(idx >= 0)
    if len(ok) < 2:
        raise InputError(truth_path, f"only {len(ok)} trajectory time(s) match the truth's "
                                     f"(tolerance {tolerance} s)")
    trans, rot, T = absolute_errors(poses[ok], tp[idx[ok]])
    s = summarize(trans)
    absolute = AbsoluteScores(matched=len(ok), trans_rmse=s["rmse"], trans_mean=s["mean"],
                              trans_max=s["max"],
                              rot_rmse_deg=math.degrees(summarize(rot)["rmse"]),
                              alignment=tuple(float(v) for v in T))
    rt, rr = relative_errors(poses[ok], tp[idx[ok]])
    relative = RelativeScores(pairs=len(rt), trans_rmse=summarize(rt)["rmse"],
                              rot_rmse_deg=math.degrees(summarize(rr)["rmse"]))
    return absolute, relative, (t[ok], trans)


@click.command("evaluate")
@input_path("trajectory")
@click.option("--relations", "relations_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Freiburg relations file (t1 t2 x y z roll pitch yaw).")
@click.option("--truth", "truth_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Truth trajectory CSV (header t,x,y,theta,...).")
@click.option("--tolerance", type=FiniteFloat(0, 3600, unit="s"), default=1e-3, show_default=True, metavar="S",
              help="Largest time difference when pairing stamps, seconds.")
@click.option("-o", "--output", "--json", "json_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Write the scores as JSON (lfcs-evaluation).")
@click.option("--png", "png_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Draw the error over time.")
@click.pass_obj
def command(state, trajectory, relations_path, truth_path, tolerance, json_path, png_path):
    """Score TRAJECTORY (lfcs run's CSV): relation metric and/or error against a truth."""
    from lfcs.errors import ConfigError
    from lfcs.io.results.evaluation_json import EvaluationReport
    from lfcs.io.trajectories.trajectory import read_trajectory
    from lfcs.io.trajectories.truth import pose_columns

    if relations_path is None and truth_path is None:
        raise ConfigError(None, "give --relations FILE and/or --truth TRAJ.csv")
    from lfcs.io.files.outputs import OutputGuard

    guard = OutputGuard(inputs=[trajectory, relations_path, truth_path],
                        outputs={"--json": json_path, "--png": png_path}).check()
    tr = read_trajectory(trajectory)
    t, poses = pose_columns(tr, trajectory)
    lost = int(np.count_nonzero(tr["lost"])) if "lost" in tr else 0
    report = {**provenance(),
              "trajectory": str(trajectory), "scans": len(t), "lost": lost,
              "lost_fraction": lost / len(t) if len(t) else 0.0}
    series = {}
    if relations_path is not None:
        report["relations"], err = _relation_scores(t, poses, relations_path, tolerance)
        series["relations"] = (err.t[err.used], err.trans[err.used])
    if truth_path is not None:
        report["absolute"], report["relative"], series["absolute"] = _truth_scores(
            t, poses, truth_path, tolerance)
    report["series"] = {name: {"t": ts.tolist(), "error": e.tolist()}
                        for name, (ts, e) in series.items()}
    doc = EvaluationReport(**report)
    _echo(doc)
    _write(guard, doc, json_path, png_path, series, tr)
    return 0


def _num(value, spec: str) -> str:
    """``value`` formatted, or ``n/a`` for a score the report leaves out (``None``)."""
    return "n/a" if value is None else format(value, spec)


def _echo(doc):
    click.echo(f"{doc.scans} scans, {doc.lost} lost ({100 * doc.lost_fraction:.1f} %)")
    r = doc.relations
    if r is not None:
        if r.used:
            click.echo(f"relations: {r.used} used, {r.missing} missing; translation "
                       f"{_num(r.trans_mean, '.4f')} +- {_num(r.trans_std, '.4f')} m (max "
                       f"{_num(r.trans_max, '.3f')}), rotation {_num(r.rot_mean_deg, '.3f')} "
                       f"+- {_num(r.rot_std_deg, '.3f')} deg")
        else:
            click.echo(f"relations: none of {r.missing} has both stamps in the trajectory")
    a = doc.absolute
    if a is not None:
        click.echo(f"absolute ({a.matched} poses, rigidly aligned): RMSE {a.trans_rmse:.4f} m, "
                   f"mean {a.trans_mean:.4f} m, max {a.trans_max:.3f} m, heading RMSE "
                   f"{a.rot_rmse_deg:.3f} deg; relative RMSE {doc.relative.trans_rmse:.4f} m, "
                   f"{doc.relative.rot_rmse_deg:.3f} deg")


def _write(guard, doc, json_path, png_path, series, tr):
    from lfcs.io.figures.runs import write_error_png
    from lfcs.io.files.jsonfile import dump_json

    paths = [p for p in (json_path, png_path) if p is not None]
    if not paths:
        return
    with guard.staged() as tmp:
        if json_path is not None:
            Path(tmp[json_path]).write_text(dump_json(doc.model_dump(mode="json")),
                                            encoding="utf-8")
        if png_path is not None:
            write_error_png(tmp[png_path], series, tr)
    for p in paths:
        click.echo(f"wrote {p}")
