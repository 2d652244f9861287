"""The deployment report of ``lfcs report``, assembled as plain data (no files, no drawing).

:func:`assemble_report` is a pure function of the validated input reports
(:class:`~lfcs.io.results.audit_outputs.AuditReportModel`,
:class:`~lfcs.io.results.evaluation_json.EvaluationReport`, trajectory columns) and
the inputs' identities (:class:`InputFile`: path, SHA-256, the command
recorded in it).  It returns a :class:`DeploymentReport`: sections of text,
tables and figure specifications (:class:`FigureSpec`: what to draw, with the
data).  :mod:`lfcs.report.figures` draws the figures and
:mod:`lfcs.report.html` writes the HTML; every string here is plain text
(escaped when written).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import PurePath as Path

import numpy as np

from lfcs.audit.observability import CLASSES
from lfcs.report.model import (DeploymentReport, FigureSpec, InputFile, Section, Table,
                               command_text, fmt, pct)
from lfcs.report.signoff import signoff_section

__all__ = ["HeightView", "assemble_report", "height_views"]


@dataclass(frozen=True)
class HeightView:
    """One audited height of an audit report (the report's own, or one of ``other_heights``)."""

    height: float
    summary: object
    worst_cells: list
    warnings: list
    rooms: list | None
    faces: object
    per_cell: object


def height_views(audit) -> list[HeightView]:
    """The audit's heights, sorted by height: its own and each of ``other_heights``."""
    own = HeightView(audit.summary.height, audit.summary, audit.worst_cells, audit.warnings,
                     audit.rooms, audit.faces, audit.per_cell)
    others = [HeightView(o.height, o.summary, o.worst_cells, o.warnings, o.rooms, o.faces,
                         o.per_cell) for o in audit.other_heights]
    return sorted([own, *others], key=lambda v: v.height)


def _faces(faces, resolution: float) -> dict:
    """The map's faces of one audited height as drawing data (segments, glass, pitch)."""
    segs = (np.asarray(faces.segments, float).reshape(-1, 2, 2) if faces is not None
            else np.zeros((0, 2, 2)))
    return {"segments": segs, "resolution": float(resolution),
            "transparent": np.asarray(faces.transparent if faces is not None else [], bool)}


def _cells(view: HeightView, resolution: float) -> dict:
    """The per-cell arrays a heatmap needs (class codes as ints, directions in radians)."""
    pc = view.per_cell
    codes = {name: code for code, name in enumerate(CLASSES)}
    return {
        "cells": np.column_stack([np.asarray(pc.x, float), np.asarray(pc.y, float)]),
        "min_eigenvalue": np.array([np.nan if v is None else v for v in pc.min_eigenvalue]),
        "weak_direction": np.radians([np.nan if v is None else v for v in pc.weak_direction_deg]),
        "klass": np.array([codes[c] for c in pc.class_], dtype=int),
        **_faces(view.faces, resolution),
    }


def _map_frame(audit) -> dict:
    """The faces at the report's own height, to draw runs on the map."""
    return {**_faces(audit.faces, audit.resolution), "height": float(audit.summary.height)}


def _summary_section(audit, source: InputFile, views) -> Section:
    comp = audit.comparison
    if comp is not None:
        why = (f"Best scanning height: {comp.best_height:g} m. {comp.reason[0].upper()}"
               f"{comp.reason[1:]}. The rule: the highest observable fraction; among heights "
               "within 1 percentage point of it, the simplest cross-section (fewest lines per "
               "scan: the plan shows no clutter or people, so the plane meeting less of the "
               "building is the safer one), then the lowest blind fraction, then the largest "
               "median smallest eigenvalue.")
    else:
        why = (f"One height audited ({audit.summary.height:g} m): give lfcs audit "
               "--compare-heights H1 H2 ... to choose the best.")
    rows = tuple((f"{v.height:g} m", fmt(v.summary.cells), pct(v.summary.observable_fraction),
                  pct(v.summary.degenerate_fraction), pct(v.summary.blind_fraction),
                  pct(v.summary.coverage), fmt(v.summary.lines_at_height),
                  fmt(v.summary.mean_lines), fmt(v.summary.median_weak_std, 3, " m"))
                 for v in views)
    table = Table(f"Every audited height (from {source.path})",
                  ("height", "cells", "observable", "degenerate", "blind", "coverage",
                   "faces in the plane", "lines per scan", "median weak std"), rows)
    s = audit.sensor
    paragraphs = (
        why,
        f"Map {audit.map.get('source', '?')}: {audit.map.get('lines', '?')} lines; cells "
        f"{audit.resolution:g} m from the {audit.free_space} free space; sensor range "
        f"{s.max_range:g} m, field of view {s.fov_deg:g}°, beams every {s.resolution_deg:g}°.",
        *(f"Warning at {v.height:g} m: {w}" for v in views for w in v.warnings),
    )
    return Section("summary", "Best height and why", paragraphs, (), (table,))


def _height_section(view: HeightView, audit, source: InputFile) -> Section:
    s = view.summary
    tag = f"{view.height:g}".replace(".", "_").replace("-", "m")
    data = _cells(view, audit.resolution)
    heat = FigureSpec(f"heatmap-{tag}", "heatmap",
                      f"Smallest information eigenvalue per cell at {view.height:g} m (log "
                      "scale; cyan ticks: the weak direction of degenerate cells; lines: the "
                      "faces in the scanning plane).", source, data)
    zones = FigureSpec(f"zones-{tag}", "zones",
                       f"Observable, degenerate and blind zones at {view.height:g} m.",
                       source, data)
    area = audit.resolution ** 2
    counts = {name: int(np.sum(data["klass"] == code)) for code, name in enumerate(CLASSES)}
    zone_rows = tuple((name, fmt(counts[name]), fmt(counts[name] * area, 4, " m²"),
                       pct(getattr(s, f"{name}_fraction"))) for name in reversed(CLASSES))
    worst = tuple((fmt(c.x, 4), fmt(c.y, 4), c.class_, fmt(c.min_eigenvalue),
                   fmt(c.weak_direction_deg, 4, "°"), fmt(c.weak_std, 3, " m"), fmt(c.n_lines))
                  for c in view.worst_cells)
    tables = (Table(f"Zones at {view.height:g} m", ("class", "cells", "area", "share"),
                    zone_rows), _layers_table(view),
              Table(f"Worst cells at {view.height:g} m (class, then smallest eigenvalue)",
                    ("x", "y", "class", "smallest eigenvalue", "weak direction", "weak std",
                     "lines seen"), worst))
    text = (f"{fmt(s.cells)} cells: {pct(s.observable_fraction)} observable, "
            f"{pct(s.degenerate_fraction)} degenerate (one direction weak), "
            f"{pct(s.blind_fraction)} blind; {pct(s.coverage)} of the free space audited"
            + (f" (the building's inside; {fmt(s.outdoor_area_m2)} m² outdoors left out)."
               if s.outdoor_area_m2 else "."),)
    return Section(f"height-{tag}", f"Audit at {view.height:g} m", text, (heat, zones), tables)


def _layers_table(view: HeightView) -> Table:
    """The faces of the scanning plane by layer: count, length, how many are glass."""
    rows = []
    if view.faces is not None and len(view.faces.segments):
        seg = np.asarray(view.faces.segments, float)
        length = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1])
        layers = np.asarray(view.faces.layer, dtype=object)
        glass = np.asarray(view.faces.transparent, bool)
        for name in sorted(set(view.faces.layer)):
            m = layers == name
            rows.append((name, fmt(int(m.sum())), fmt(float(length[m].sum()), 4, " m"),
                         fmt(int(glass[m].sum()))))
    return Table(f"Faces in the scanning plane at {view.height:g} m, by layer",
                 ("layer", "faces", "length", "glass"), tuple(rows))


def _rooms_section(views, source: InputFile) -> Section | None:
    with_rooms = [v for v in views if v.rooms]
    if not with_rooms:
        return None
    names = list(dict.fromkeys(r.name for v in with_rooms for r in v.rooms))
    by = {(v.height, r.name): r for v in with_rooms for r in v.rooms}
    rows = tuple((name, *(x for v in with_rooms for x in (
        fmt(by[v.height, name].cells) if (v.height, name) in by else "—",
        pct(by[v.height, name].fraction) if (v.height, name) in by else "—")))
        for name in names)
    columns = ("room", *(x for v in with_rooms for x in (f"cells at {v.height:g} m",
                                                          f"observable at {v.height:g} m")))
    data = {"names": names, "heights": [v.height for v in with_rooms],
            "fractions": [[by[v.height, n].fraction if (v.height, n) in by else None
                           for n in names] for v in with_rooms]}
    fig = FigureSpec("rooms", "rooms", "Observable share of each room's cells, per height.",
                     source, data)
    return Section("rooms", "Rooms", (f"{len(names)} rooms (the plan's spaces).",), (fig,),
                   (Table("Per room", columns, rows),))


def _evaluation_parts(evaluations):
    figures, rows = [], []
    for k, (src, ev) in enumerate(evaluations):
        a, r, rel = ev.absolute, ev.relations, ev.relative
        untracked = ev.lost_fraction if ev.untracked_fraction is None else ev.untracked_fraction
        rows.append((src.path, ev.trajectory, fmt(ev.scans), pct(untracked),
                     fmt(a.trans_rmse, 3, " m") if a else "—",
                     fmt(a.trans_max, 3, " m") if a else "—",
                     fmt(rel.trans_rmse, 3, " m") if rel else "—",
                     (f"{fmt(r.trans_mean, 3)} ± {fmt(r.trans_std, 3)} m" if r and r.used
                      else "—")))
        series = {name: (np.asarray(s.t, float), np.asarray(s.error, float))
                  for name in ("relations", "absolute")
                  if ev.series is not None and (s := getattr(ev.series, name)) is not None
                  and len(s.t)}
        if series:
            figures.append(FigureSpec(f"error-{k + 1}", "error",
                                      f"Error over time of {ev.trajectory} ({src.path}).", src,
                                      {"series": series}))
    if len(evaluations) > 1:  # e.g. one simulated run per height and crowd density
        figures.insert(0, FigureSpec("scores", "scores", "Errors of every evaluated run side by "
                                     "side (ATE RMSE against a truth, mean relation error "
                                     "against benchmark relations).", evaluations[0][0],
                                     {"labels": [Path(src.path).name for src, _ in evaluations],
                                      "ate": [ev.absolute.trans_rmse if ev.absolute else None
                                              for _, ev in evaluations],
                                      "relation": [ev.relations.trans_mean if ev.relations
                                                   else None for _, ev in evaluations]},
                                     tuple(src for src, _ in evaluations[1:])))
    table = Table("Evaluations (lfcs evaluate)", ("file", "trajectory", "scans", "not tracked",
                                                  "ATE RMSE", "ATE max", "RPE RMSE",
                                                  "relation error"), tuple(rows))
    return figures, table


def _route_figure(k: int, src, tr, frame: dict, std, lost) -> FigureSpec:
    """The trajectory drawn on the map, coloured by the filter's position std (cm)."""
    xy = np.column_stack([np.asarray(tr["x"], float), np.asarray(tr["y"], float)])
    data = {**frame, "cells": xy, "std_cm": None if std is None else 100.0 * std, "lost": lost}
    return FigureSpec(f"route-{k + 1}", "route",
                      f"The trajectory on the map at {frame['height']:g} m, coloured by the "
                      f"filter's own position std (cm); lost or unconfirmed scans in red "
                      f"({src.path}).", src, data)


def _trajectory_parts(trajectories, frame: dict):
    figures, rows = [], []
    for k, (src, tr) in enumerate(trajectories):
        t = np.asarray(tr["t"], float)
        std = (np.sqrt(np.maximum(tr["cov_xx"] + tr["cov_yy"], 0.0))
               if "cov_xx" in tr and "cov_yy" in tr else None)
        lost = np.asarray(tr["status"]) != "tracking"      # lost or unconfirmed
        matched = np.asarray(tr["n_matched"], float) if "n_matched" in tr else None
        rows.append((src.path, fmt(len(t)), fmt(int(lost.sum())),
                     fmt(float(t[-1] - t[0]) if len(t) else None, 4, " s"),
                     fmt(float(np.mean(matched)) if matched is not None and len(t) else None),
                     fmt(float(np.median(std)) if std is not None and len(t) else None, 3, " m"),
                     fmt(float(np.max(std)) if std is not None and len(t) else None, 3, " m")))
        if len(t):
            figures.append(_route_figure(k, src, tr, frame, std, lost))
            figures.append(FigureSpec(f"track-{k + 1}", "track",
                                      f"The filter's own position uncertainty and matched lines "
                                      f"over time ({src.path}).", src,
                                      {"t": t, "std": std, "matched": matched, "lost": lost}))
    table = Table("Trajectories (lfcs run --out)",
                  ("file", "scans", "not tracked", "duration", "lines matched per scan",
                   "median position std", "largest position std"), tuple(rows))
    return figures, table


def _runs_section(evaluations, trajectories, frame: dict) -> Section | None:
    if not evaluations and not trajectories:
        return None
    figures, tables = [], []
    if evaluations:
        figs, table = _evaluation_parts(evaluations)
        figures += figs
        tables.append(table)
    if trajectories:
        figs, table = _trajectory_parts(trajectories, frame)
        figures += figs
        tables.append(table)
    text = ("Errors against the truth or the benchmark relations (lfcs evaluate), and the "
            "filter's own uncertainty (the trajectory's covariance: position std = "
            "sqrt(cov_xx + cov_yy)).",)
    return Section("runs", "Localization runs", text, tuple(figures), tuple(tables))


def _provenance_section(figures, inputs, version: str) -> Section:
    fig_rows = tuple((f"Fig. {k + 1}", f.caption, "; ".join(i.path for i in f.sources),
                      "; ".join(command_text(i.command) for i in f.sources))
                     for k, f in enumerate(figures))
    in_rows = tuple((i.path, i.kind, fmt(i.size), i.sha256, i.lfcs_version or "—",
                     command_text(i.command)) for i in inputs)
    return Section("provenance", "Figures and inputs", (f"Written by lfcs {version}.",), (), (
        Table("Every figure and the command that produced its data",
              ("figure", "caption", "from", "command"), fig_rows),
        Table("Input files", ("file", "kind", "bytes", "SHA-256", "lfcs version", "command"),
              in_rows)))


def assemble_report(audit, audit_file: InputFile, *, evaluations=(), trajectories=(),
                    signoffs=(), version: str, command=()) -> DeploymentReport:
    """The deployment report of an audit and, optionally, of runs.

    Parameters
    ----------
    audit : AuditReportModel
    audit_file : InputFile
    evaluations : sequence of (InputFile, EvaluationReport)
    trajectories : sequence of (InputFile, dict of ndarray)
        Trajectory columns (:func:`lfcs.io.trajectories.trajectory.read_trajectory`).
    signoffs : sequence of (InputFile, SignoffReport)
        ``lfcs signoff`` reports (:mod:`lfcs.report.signoff`).
    version : str
        lfcs version writing the report.
    command : sequence of str
        The ``lfcs report`` command line.

    Returns
    -------
    DeploymentReport
    """

    views = height_views(audit)
    sections = [_summary_section(audit, audit_file, views),
                *(_height_section(v, audit, audit_file) for v in views)]
    for extra in (_rooms_section(views, audit_file), _runs_section(evaluations, trajectories, _map_frame(audit)),
                  signoff_section(signoffs)):
        if extra is not None:
            sections.append(extra)
    figures = [f for s in sections for f in s.figures]
    inputs = [audit_file, *(e[0] for e in evaluations), *(t[0] for t in trajectories),
              *(s[0] for s in signoffs)]
    sections.append(_provenance_section(figures, inputs, version))
    title = f"Deployment report: {audit.map.get('source', audit_file.path)}"
    return DeploymentReport(title, version, command_text(command), tuple(sections))
