"""``lfcs extract``: lines with ``(rho, alpha)`` covariances from every scan of a log.

The log reader is chosen by the file suffix (``--reader`` to force one); the
extractor by name (``--extractor``, default ``split-and-merge``).  The JSON
(:mod:`lfcs.io.lines_json`) is streamed to a temporary file and renamed on
success; ``--png DIR`` pictures (points, lines with their magnified 2-sigma
bands, and the 2-sigma ellipses of each line's ``(rho, alpha)``) are rendered
in memory and written only when the whole log was read.
"""

from __future__ import annotations

import io
import math
import time
from pathlib import Path

import click
import numpy as np

from ..errors import InputError
from .options import FiniteFloat
from .options import CliState, ensure_output_dir, progress_bar, quiet_option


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


def _band(lines, k, gain, samples=24):
    """Polygon (m, 2) of the 2-sigma band of line ``k`` along its segment, widened ``gain`` x."""
    u = np.array([np.cos(lines.alpha[k]), np.sin(lines.alpha[k])])
    v = np.array([-u[1], u[0]])
    s = np.linspace(lines.start[k] @ v, lines.end[k] @ v, samples)
    R = lines.covariance[k]
    half = 2.0 * gain * np.sqrt(np.maximum(R[0, 0] - 2 * s * R[0, 1] + s * s * R[1, 1], 0))
    centre = lines.rho[k] * u + s[:, None] * v  # across-line offset d(rho) - s d(alpha)
    return np.vstack([centre + half[:, None] * u, (centre - half[:, None] * u)[::-1]])


def _ellipse(R, sigmas=2.0, samples=64):
    """Points (samples, 2) of the ``sigmas`` ellipse of a 2x2 covariance, centred at 0."""
    evals, evecs = np.linalg.eigh(R)
    t = np.linspace(0, 2 * np.pi, samples)
    circle = np.stack([np.cos(t), np.sin(t)], 1) * sigmas * np.sqrt(np.maximum(evals, 0))
    return circle @ evecs.T


def _render(scan, lines, t: float, index: int) -> bytes:
    """PNG bytes of one scan: points and lines with their 2-sigma bands (left), the 2-sigma
    ellipses of ``(rho, alpha)`` in mm and mrad (right)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax_cov) = plt.subplots(1, 2, figsize=(10, 5), width_ratios=(3, 2))
    pts = scan.points()
    ax.plot(pts[:, 0], pts[:, 1], ".", ms=2, color="0.55")
    ax.plot([0], [0], "k^", ms=6)
    extent = float(np.ptp(pts, axis=0).max()) if len(pts) > 1 else 1.0
    gain = 1.0
    if len(lines):
        typical = float(np.median([np.ptp(_band(lines, k, 1.0, 3)[[1, 4], :], axis=0).max()
                                   for k in range(len(lines))]))  # 2σ width at the midpoint
        gain = 10.0 ** max(0, math.ceil(math.log10(0.01 * max(extent, 1e-3) / max(typical, 1e-9))))
    for k in range(len(lines)):
        color = f"C{(0, 1, 2, 3, 4, 5, 6, 8, 9)[k % 9]}"  # not C7: the points' grey
        ax.plot(*np.stack([lines.start[k], lines.end[k]], 1), "-", lw=1.5, color=color)
        ax.fill(*_band(lines, k, gain).T, color=color, alpha=0.3, lw=0)
        ellipse = _ellipse(lines.covariance[k]) * [1e3, 1e3]
        ax_cov.plot(ellipse[:, 0], ellipse[:, 1], color=color, lw=1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (sensor frame)")
    ax.set_ylabel("y [m]")
    ax.set_title(f"scan {index}, t = {t:.3f} s: {len(lines)} lines (2σ bands ×{gain:g})",
                 fontsize=9)
    ax_cov.set_xlabel("ρ error [mm]")
    ax_cov.set_ylabel("α error [mrad]")
    ax_cov.set_title("2σ ellipses of (ρ, α)", fontsize=9)
    ax_cov.axhline(0, color="0.8", lw=0.5)
    ax_cov.axvline(0, color="0.8", lw=0.5)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return buf.getvalue()


def _picture_name(count: int) -> str:
    return f"scan-{count:06d}.png"


def _guard(scans, json_out, png_dir, png_count, png_every):
    """The JSON and every picture --png may write, checked against the input."""
    from ..io.outputs import OutputGuard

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


@click.command("extract")
@click.argument("scans", type=click.Path(path_type=Path))
@click.option("--json", "json_out", type=click.Path(dir_okay=False, path_type=Path),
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
@click.option("--fov", "fov_deg", type=FiniteFloat(1, 360, unit="deg"), default=None, metavar="DEG",
              help="Field of view of CARMEN FLASER scans, degrees (default 180).")
@click.option("--limit", type=click.IntRange(min=1), default=None, metavar="N",
              help="Only the first N scans.")
@quiet_option
@click.pass_obj
def command(state: CliState, scans, json_out, png_dir, png_count, png_every, extractor,
            reader, fov_deg, limit, quiet):
    """Extract lines with (rho, alpha) covariances from every scan of SCANS."""
    from ..io.lines_json import LinesJsonWriter
    from ..scan import ScanEvent

    guard = _guard(scans, json_out, png_dir, png_count, png_every)
    log_reader = _reader(state, scans, reader, fov_deg)
    line_extractor = state.registries.extractors.create(extractor)
    pictures, n_lines, elapsed = [], 0, 0.0
    with guard.staged() as tmp, LinesJsonWriter(tmp[json_out]) as out, \
            progress_bar("extract", limit, quiet=quiet) as advance:
        for event in log_reader.read(scans):
            if not isinstance(event, ScanEvent):
                continue
            t0 = time.perf_counter()
            lines = line_extractor.extract(event.scan)
            if out.count:  # the first call may compile the extractor: not timed
                elapsed += time.perf_counter() - t0
            if png_dir is not None and len(pictures) < png_count and out.count % png_every == 0:
                pictures.append((_picture_name(out.count),
                                 _render(event.scan, lines, event.t, out.count)))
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
