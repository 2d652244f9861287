"""``lfcs extract``: lines with ``(rho, alpha)`` covariances from every scan of a log.

The log reader is chosen by the file suffix (``--reader`` to force one); the
extractor by name (``--extractor``, default ``split-and-merge``).  The JSON
(:mod:`lfcs.io.results.lines_json`) is streamed to a temporary file and renamed on
success; ``--png DIR`` pictures (points, lines with their magnified 2-sigma
bands, and the 2-sigma ellipses of each line's ``(rho, alpha)``) are rendered
in memory and written only when the whole log was read.
"""

from __future__ import annotations

import time
from pathlib import Path

import click

from lfcs.cli.options import (CliState, FiniteFloat, progress_bar, quiet_option, renamed,
                              scan_total)
from lfcs.errors import InputError
from lfcs.io.figures.scans import scan_lines_png


def _reader(state: CliState, path: Path, name: str | None, fov_deg: float | None):
    registry = state.registries.log_readers
    spec = registry.for_file(path, name, hint="choose one with --reader")
    params = {}
    if fov_deg is not None:
        if "fov_deg" not in spec.params.model_fields:
            raise click.BadParameter(f"the {spec.name!r} reader has no field of view",
                                     param_hint="--fov")
        params["fov_deg"] = fov_deg
    return registry.create(spec.name, params)


def _picture_name(count: int) -> str:
    return f"scan-{count:06d}.png"


def _guard(scans, json_out, png_dir, png_count, png_every):
    """The JSON and every picture --png may write, checked against the input."""
    from lfcs.io.files.outputs import OutputGuard

    pictures = [] if png_dir is None else [png_dir / _picture_name(k * png_every)
                                          for k in range(png_count)]
    guard = OutputGuard(inputs=[scans], outputs={"--json": json_out},
                        directories={"--png": png_dir})
    for path in pictures:
        guard.add_output(path, "--png")
    return guard.check()


def _write_pictures(directory: Path, pictures, tmp) -> None:
    written = {directory / name for name, _ in pictures}
    for name, data in pictures:
        tmp[directory / name].write_bytes(data)
    for path in [p for p in tmp if p.parent == directory and p not in written]:
        del tmp[path]  # fewer scans than pictures asked for


def _total(path, limit, quiet):
    """The progress total: the log's scans, at most ``--limit``."""
    total = scan_total(path, quiet)
    return limit if total is None else (total if limit is None else min(total, limit))


@click.command("extract")
@click.argument("scans", type=click.Path(path_type=Path))
@click.option("-o", "--output", "--json", "json_out", type=click.Path(dir_okay=False, path_type=Path),
              required=True, help="Output JSON: the lines of every scan.")
@click.option("--png", "png_dir", type=click.Path(file_okay=False, path_type=Path),
              default=None, help="Directory for pictures of some scans.")
@click.option("--png-count", type=click.IntRange(0, 1000), default=10, show_default=True,
              help="How many pictures --png writes (at most 1000).")
@click.option("--png-every", type=click.IntRange(min=1), default=100, show_default=True,
              help="Picture every N-th scan (from the first).")
@click.option("--extractor", default="split-and-merge", show_default=True,
              help="Registered line extractor.")
@click.option("--reader", default=None, help="Log reader name (default: by file suffix).")
@renamed("--fov-deg", "fov_deg", old=("--fov",), type=FiniteFloat(1, 360, unit="deg"),
         default=None, metavar="DEG",
              help="Field of view of CARMEN FLASER scans, degrees (default 180).")
@click.option("--limit", type=click.IntRange(min=1), default=None, metavar="N",
              help="Only the first N scans.")
@quiet_option
@click.pass_obj
def command(state: CliState, scans, json_out, png_dir, png_count, png_every, extractor,
            reader, fov_deg, limit, quiet):
    """Extract lines with (rho, alpha) covariances from every scan of SCANS."""
    from lfcs.io.results.lines_json import LinesJsonWriter
    from lfcs.scans.scan import ScanEvent

    guard = _guard(scans, json_out, png_dir, png_count, png_every)
    log_reader = _reader(state, scans, reader, fov_deg)
    line_extractor = state.registries.extractors.create(extractor)
    pictures, n_lines, elapsed = [], 0, 0.0
    with guard.staged() as tmp, LinesJsonWriter(tmp[json_out]) as out, \
            progress_bar("extract", _total(scans, limit, quiet), quiet=quiet,
                         unit="scans") as advance:
        for event in log_reader.read(scans):
            if not isinstance(event, ScanEvent):
                continue
            t0 = time.perf_counter()
            lines = line_extractor.extract(event.scan)
            if out.count:  # the first call may compile the extractor: not timed
                elapsed += time.perf_counter() - t0
            if png_dir is not None and len(pictures) < png_count and out.count % png_every == 0:
                pictures.append((_picture_name(out.count),
                                 scan_lines_png(event.scan, lines, event.t, out.count)))
            out.write(event.t, lines)
            n_lines += len(lines)
            advance()
            if limit is not None and out.count >= limit:
                break
        if out.count == 0:
            raise InputError(scans, "contains no laser scans")
        if png_dir is not None:
            _write_pictures(png_dir, pictures, tmp)
    if not quiet:
        timing = f", {1e6 * elapsed / (out.count - 1):.0f} µs/scan" if out.count > 1 else ""
        click.echo(f"{out.count} scans, {n_lines} lines ({n_lines / out.count:.2f} per scan)"
                   f"{timing} -> {json_out}")
    return 0
