"""``lfcs unevenness``: the unevenness index U and roughness indicators of laser scans over time.

Each SCANS file (any registered log reader, chosen by suffix or ``--reader``)
is one candidate scanning height.  Per scan: ``U, P, C, Ra, Rq, Rt, Ry, HSC``
(:mod:`lfcs.scans.unevenness`); per file: their mean and variance over time
(streaming).  With several files: the ranking of the heights (lowest mean U,
ties by lower variance) and the unevenness ratios Upsilon (Eq. 3).
"""

from __future__ import annotations

import math
from pathlib import Path

import click
import numpy as np

from lfcs.cli.options import (COORDINATE, CliState, finite_floats, progress_bar, quiet_option,
                              scan_total)
from lfcs.errors import InputError
from lfcs.io.files.atomic import atomic_write_text
from lfcs.io.figures.scans import write_unevenness_png
from lfcs.io.files.jsonfile import dump_json
from lfcs.io.results.reports import UnevennessReport


def _reader_for(state: CliState, path: Path, name: str | None):
    registry = state.registries.log_readers
    spec = registry.for_file(path, name, hint="choose one with --reader")
    return spec.name, registry.create(spec.name)


def _num(value):
    value = float(value)
    return value if math.isfinite(value) else None


def _scan_rows(path: Path, reader, options: dict, quiet: bool, chunk: int = 256):
    """Indicators of every scan of one file: times (T,), rows (T, 8), batched by beam count."""
    from lfcs.scans.scan import ScanEvent
    from lfcs.scans.unevenness import laser_scan_profile, scan_indicators

    times, rows, points, valid = [], [], [], []

    def flush():
        if points:
            rows.append(scan_indicators(np.stack(points), np.stack(valid), **options))
            points.clear()
            valid.clear()

    with progress_bar(f"unevenness {path.name}", scan_total(path, quiet), quiet=quiet,
                      unit="scans") as advance:
        for event in reader.read(path):
            if not isinstance(event, ScanEvent):
                continue
            p, v = laser_scan_profile(event.scan)
            if len(points) >= chunk or (points and len(v) != len(valid[0])):
                flush()
            points.append(p)
            valid.append(v)
            times.append(event.t)
            advance()
        flush()
    if not rows:
        raise InputError(path, "contains no laser scans")
    return np.asarray(times), np.vstack(rows)


def _summary(rows):
    from lfcs.scans.statistics import RunningStats
    from lfcs.scans.unevenness import INDICATORS

    stats = RunningStats(len(INDICATORS)).update(rows)
    var = stats.variance()
    return {name: {"mean": _num(stats.mean[k]) if stats.count[k] else None,
                   "variance": _num(var[k]), "std": _num(math.sqrt(var[k])) if np.isfinite(var[k])
                   else None, "count": int(stats.count[k])}
            for k, name in enumerate(INDICATORS)}


def _input_record(path, reader_name, height, times, rows, summary):
    from lfcs.scans.unevenness import INDICATORS

    scans = [{"t": float(t), **{name: _num(v) for name, v in zip(INDICATORS, row)}}
             for t, row in zip(times, rows)]
    return {"path": str(path), "reader": reader_name, "height": height,
            "summary": summary, "scans": scans}


def _comparison(records):
    """Ranking and Upsilon between inputs (only with two or more)."""
    from lfcs.scans.statistics import rank_heights
    from lfcs.scans.unevenness import unevenness_ratio

    labels = [r["height"] if r["height"] is not None else r["path"] for r in records]

    def mean(record, key):
        value = record["summary"][key]["mean"]
        return math.nan if value is None else value

    ranked = rank_heights([(lab, mean(r, "U"), r["summary"]["U"]["variance"] or math.nan)
                           for lab, r in zip(labels, records)])
    upsilon = [[_num(unevenness_ratio(mean(a, "P"), mean(a, "C"), mean(b, "P"), mean(b, "C")))
                for b in records] for a in records]
    return {"ranking": [{"height": s.height, "rank": s.rank, "mean_U": _num(s.mean),
                         "variance_U": _num(s.variance)} for s in ranked],
            "upsilon": {"labels": labels, "values": upsilon,
                        "definition": "mean P_i / mean P_j (Eq. 3, equal chords)"}}


def _echo_summary(records):
    head = f"{'input':<40} {'scans':>6} {'mean U':>9} {'var U':>11} {'mean Rq [m]':>12}"
    click.echo(head)
    def fmt(value, spec):
        return "n/a" if value is None else format(value, spec)

    for r in records:
        s = r["summary"]
        name = str(r["height"]) if r["height"] is not None else Path(r["path"]).name
        click.echo(f"{name[:40]:<40} {len(r['scans']):>6} {fmt(s['U']['mean'], '9.4f')} "
                   f"{fmt(s['U']['variance'], '11.4g')} {fmt(s['Rq']['mean'], '12.4f')}")


@click.command("unevenness")
@click.argument("scans", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("-o", "--output", "--json", "json_out", type=click.Path(dir_okay=False, path_type=Path),
              required=True, help="Output JSON: per-scan indicators and their time statistics.")
@click.option("--png", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Plot of U over time.")
@click.option("--window", type=click.IntRange(2, 1_000_000), default=None, metavar="N",
              help="Compute on disjoint windows of N beams (mean over windows).")
@click.option("--heights", default=None, metavar="H1,H2,...",
              help="Scanning height (metres) of each SCANS file, for the ranking.")
@click.option("--invalid", type=click.Choice(["bridge", "break"]), default="bridge",
              show_default=True, help="Invalid beams: join their neighbours, or break P there.")
@click.option("--reader", default=None, help="Log reader name (default: by file suffix).")
@quiet_option
@click.pass_obj
def command(state: CliState, scans, json_out, png, window, heights, invalid, reader, quiet):
    """U = P/C (paper §3) and roughness indicators of SCANS, per scan and over time."""
    from lfcs.io.files.outputs import OutputGuard

    guard = OutputGuard(inputs=scans, outputs={"--json": json_out, "--png": png}).check()
    height_values = _parse_heights(heights, len(scans))
    options = {"window": window, "invalid": invalid}
    records = []
    for path, height in zip(scans, height_values):
        name, log_reader = _reader_for(state, path, reader)
        times, rows = _scan_rows(path, log_reader, options, quiet)
        records.append(_input_record(path, name, height, times, rows, _summary(rows)))
    doc = {"window": window, "invalid": invalid, "inputs": records}
    if len(records) > 1:
        doc.update(_comparison(records))
    UnevennessReport.model_validate(doc)  # the published schema is what we write
    with guard.staged() as tmp:
        if png is not None:
            write_unevenness_png(tmp[png], records)
        atomic_write_text(tmp[json_out], dump_json(doc))
    if not quiet:
        _echo_summary(records)
        click.echo(f"wrote {json_out}" + (f" and {png}" if png is not None else ""))
    return 0


def _parse_heights(text, count):
    if text is None:
        return [None] * count
    values = finite_floats(text, "--heights", kind=COORDINATE)
    if len(values) != count:
        raise click.BadParameter(f"{len(values)} heights for {count} SCANS files",
                                 param_hint="--heights")
    return values
