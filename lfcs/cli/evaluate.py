"""``lfcs evaluate``: score a trajectory on benchmark relations or against a truth trajectory.

By default only the rows ``lfcs run`` tracked are scored (``status`` =
``tracking``): the rows before a ``--global`` start is confirmed and the rows
while lost are reported apart, with the relations that have an end on one of
them.  ``--rows all`` scores every row, as before; the JSON keeps that figure
too (``relations_all_rows``).
"""

from __future__ import annotations

import math
from pathlib import Path

import click
import numpy as np

from lfcs.cli.options import FiniteFloat, input_path, provenance


def _scores(err, outside: int):
    from lfcs.io.results.evaluation_json import RelationScores
    from lfcs.localization.evaluation import summarize

    tr, rot = summarize(err.trans), summarize(np.degrees(err.rot))
    used = int(err.used.sum())
    untracked = int(err.untracked.sum())

    def val(x):
        return None if not used or not math.isfinite(x) else x

    return RelationScores(used=used, missing=int(len(err.used)) - used - untracked,
                          untracked=untracked, outside=outside,
                          trans_mean=val(tr["mean"]), trans_std=val(tr["std"]),
                          trans_max=val(tr["max"]), rot_mean_deg=val(rot["mean"]),
                          rot_std_deg=val(rot["std"]), rot_max_deg=val(rot["max"]))


def _relation_scores(t, poses, tracked, rel_path, tolerance, window):
    """``(scores, scores of every row, errors)`` on the relations inside ``window``."""
    from lfcs.io.trajectories.relations import read_relations
    from lfcs.localization.evaluation import relation_errors, relations_within

    rel = read_relations(rel_path)
    inside = relations_within(rel.t1, rel.t2, *window)
    outside = int(np.count_nonzero(~inside))
    t1, t2, pose = rel.t1[inside], rel.t2[inside], rel.pose[inside]
    err = relation_errors(t, poses, t1, t2, pose, tolerance, tracked)
    every = relation_errors(t, poses, t1, t2, pose, tolerance)
    return _scores(err, outside), _scores(every, outside), err


def _truth_scores(t, poses, scored, truth_path, tolerance):
    from lfcs.errors import InputError
    from lfcs.io.results.evaluation_json import AbsoluteScores, RelativeScores
    from lfcs.io.trajectories.truth import read_truth
    from lfcs.localization.evaluation import absolute_errors, relative_errors, summarize
    from lfcs.localization.mapbuild.posematch import match_by_time

    tt, tp = read_truth(truth_path)
    idx = match_by_time(t, tt, 0.0, tolerance)
    ok = np.flatnonzero((idx >= 0) & scored)
    if len(ok) < 2:
        raise InputError(truth_path, f"only {len(ok)} scored trajectory time(s) match the "
                                     f"truth's (tolerance {tolerance} s; rows not tracked "
                                     "count with --rows all only)")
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


def _rows_report(t, status) -> dict:
    """The row counts and the spans not tracked, for the report."""
    from lfcs.localization.evaluation import status_spans
    from lfcs.localization.records import LOST, TRACKING, UNCONFIRMED

    n = len(t)
    counts = {s: int(np.count_nonzero(status == s)) for s in (TRACKING, UNCONFIRMED, LOST)}
    spans = [{"status": s, "t_start": a, "t_end": b, "rows": k}
             for s, a, b, k in status_spans(t, status) if s != TRACKING]
    return {"scans": n, "tracked": counts[TRACKING], "unconfirmed": counts[UNCONFIRMED],
            "lost": counts[LOST], "lost_fraction": counts[LOST] / n if n else 0.0,
            "untracked_fraction": (n - counts[TRACKING]) / n if n else 0.0,
            "untracked_spans": spans}


@click.command("evaluate")
@input_path("trajectory")
@click.option("--relations", "relations_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Freiburg relations file (t1 t2 x y z roll pitch yaw).")
@click.option("--truth", "truth_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Truth trajectory: CSV (header t,x,y,theta,...) or TUM "
                                 "(t x y z qx qy qz qw).")
@click.option("--tolerance", type=FiniteFloat(0, 3600, unit="s"), default=1e-3, show_default=True, metavar="S",
              help="Largest time difference when pairing stamps, seconds.")
@click.option("--rows", type=click.Choice(["tracked", "all"]), default="tracked",
              show_default=True, help="Score the tracked rows only, or every row (lost and "
                                      "unconfirmed ones too, the figure before version 3).")
@click.option("--start", type=FiniteFloat(unit="s"), default=None, metavar="S",
              help="Score only relations (and truth poses) from this time on, seconds.")
@click.option("--end", type=FiniteFloat(unit="s"), default=None, metavar="S",
              help="... and up to this time, seconds.")
@click.option("-o", "--output", "--json", "json_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Write the scores as JSON (lfcs-evaluation).")
@click.option("--png", "png_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Draw the error over time.")
@click.pass_obj
def command(state, trajectory, relations_path, truth_path, tolerance, rows, start, end,
            json_path, png_path):
    """Score TRAJECTORY (lfcs run's CSV or a TUM file): relation metric and/or error against a truth."""
    from lfcs.errors import ConfigError
    from lfcs.io.results.evaluation_json import EvaluationReport
    from lfcs.io.trajectories.trajectory import read_trajectory, tracked_rows
    from lfcs.io.trajectories.truth import pose_columns

    if relations_path is None and truth_path is None:
        raise ConfigError(None, "give --relations FILE and/or --truth TRAJ.csv")
    window = (-math.inf if start is None else start, math.inf if end is None else end)
    if window[0] > window[1]:
        raise ConfigError(None, f"--start {start:g} is after --end {end:g}")
    from lfcs.io.files.outputs import OutputGuard

    guard = OutputGuard(inputs=[trajectory, relations_path, truth_path],
                        outputs={"--json": json_path, "--png": png_path}).check()
    tr = read_trajectory(trajectory)
    t, poses = pose_columns(tr, trajectory)
    tracked = tracked_rows(tr)
    scored = tracked if rows == "tracked" else np.ones(len(t), bool)
    report = {**provenance(), "trajectory": str(trajectory), "rows": rows,
              "start": start, "end": end, **_rows_report(t, tr["status"])}
    series = {}
    if relations_path is not None:
        report["relations"], report["relations_all_rows"], err = _relation_scores(
            t, poses, scored, relations_path, tolerance, window)
        series["relations"] = (err.t[err.used], err.trans[err.used])
    if truth_path is not None:
        in_window = scored & (t >= window[0]) & (t <= window[1])
        report["absolute"], report["relative"], series["absolute"] = _truth_scores(
            t, poses, in_window, truth_path, tolerance)
    report["series"] = {name: {"t": ts.tolist(), "error": e.tolist()}
                        for name, (ts, e) in series.items()}
    doc = EvaluationReport(**report)
    _echo(doc)
    _write(guard, doc, json_path, png_path, series, tr)
    return 0


def _echo(doc):
    click.echo(f"{doc.scans} scans: {doc.tracked} tracked, {doc.unconfirmed} unconfirmed "
               f"(before --global confirmed a pose), {doc.lost} lost "
               f"({100 * doc.untracked_fraction:.1f} % not tracked)")
    spans = doc.untracked_spans or []
    for s in spans[:3]:
        click.echo(f"  {s.status}: t {s.t_start:.3f} .. {s.t_end:.3f} s ({s.rows} rows)")
    if len(spans) > 3:
        click.echo(f"  ... {len(spans) - 3} more span(s) not tracked")
    which = "tracked rows" if doc.rows == "tracked" else "every row"
    _echo_relations(f"relations ({which})", doc.relations)
    if doc.rows == "tracked" and doc.relations is not None and doc.relations.untracked:
        _echo_relations("relations (every row, lost and unconfirmed too)",
                        doc.relations_all_rows)
    a = doc.absolute
    if a is not None:
        click.echo(f"absolute ({a.matched} poses of {which}, rigidly aligned): RMSE "
                   f"{a.trans_rmse:.4f} m, mean {a.trans_mean:.4f} m, max {a.trans_max:.3f} m, "
                   f"heading RMSE {a.rot_rmse_deg:.3f} deg; relative RMSE "
                   f"{doc.relative.trans_rmse:.4f} m, {doc.relative.rot_rmse_deg:.3f} deg")


def _num(value, spec: str) -> str:
    """``value`` formatted, or ``n/a`` for a score the report leaves out (``None``)."""
    return "n/a" if value is None else format(value, spec)


def _echo_relations(label, r):
    if r is None:
        return
    counts = (f"{r.used} used, {r.missing} missing, {r.untracked} with an end not tracked"
              + (f", {r.outside} outside --start/--end" if r.outside else ""))
    if r.used:
        click.echo(f"{label}: {counts}; translation {_num(r.trans_mean, '.4f')} +- "
                   f"{_num(r.trans_std, '.4f')} m (max {_num(r.trans_max, '.3f')}), rotation "
                   f"{_num(r.rot_mean_deg, '.3f')} +- {_num(r.rot_std_deg, '.3f')} deg")
    else:
        click.echo(f"{label}: {counts}; none scored")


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
