"""``lfcs convert``: a floor plan (DXF, segments JSON, any plan-reader plugin) to a line map.

Reads PLAN with the plan reader registered for its suffix (or ``--reader``),
checks that its unit gives a plausible building, cleans, orients and gives
covariances to every face (:func:`lfcs.convert.plan_to_linemap`) and writes
the native JSON map atomically.  A summary goes to standard error.
"""

from __future__ import annotations

from pathlib import Path

import click

from ..errors import InputError
from .options import (CliState, ensure_output_dir, height_option, input_path, output_option,
                      progress_bar, quiet_option, stderr_console)

__all__ = ["command", "parse_seed", "read_plan", "plan_reader", "plan_linemap"]


def parse_seed(text: str):
    """``"X,Y"`` (metres) -> ``(x, y)``, or :class:`InputError`."""
    import math

    parts = text.split(",")
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        raise InputError(None, f"--seed {text!r}: expected X,Y in metres, e.g. --seed 2.5,4") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InputError(None, f"--seed {text!r}: coordinates must be finite")
    return x, y


def plan_reader(state: CliState, path: Path, name: str | None):
    registry = state.registries.plan_readers
    spec = registry.for_file(path, name, hint="choose one with --reader")
    return registry.create(spec.name)


def read_plan(state: CliState, path: Path, *, reader=None, layers=(), layer_config=None,
              units=None, quiet=False):
    """Read a plan with the registered reader (progress bar on stderr)."""
    from ..layers import read_layer_config
    from ..plan import PlanReadOptions

    patterns = [p for item in layers for p in item.split(",") if p] or None
    config = read_layer_config(layer_config) if layer_config is not None else None
    reader_obj = plan_reader(state, path, reader)
    with progress_bar(f"reading {path.name}", None, quiet=quiet) as advance:
        seen = [0]

        def progress(done, total=None):
            advance(max(int(done) - seen[0], 0))
            seen[0] = max(seen[0], int(done))

        options = PlanReadOptions(layers=patterns, layer_config=config, units=units,
                                  progress=progress)
        plan = reader_obj.read(path, options)
    from ..limits import check_extent

    check_extent(path, plan.segments)  # every plan reader, built-in or plugin
    return plan


def plan_linemap(path: Path, plan, seeds=None):
    """:func:`lfcs.convert.plan_to_linemap` with every error naming the plan file.

    The one conversion of ``convert``, ``audit`` (plans) and ``validate``, so
    the three give the same verdict and message on the same plan.
    """
    from ..convert import plan_to_linemap
    from ..errors import GeometryError

    try:
        return plan_to_linemap(plan, seeds=seeds)
    except GeometryError as exc:
        raise InputError(path, str(exc)) from None
    except InputError as exc:
        if exc.path is None:
            raise InputError(path, exc.problem) from None
        raise


def _counts_line(counts: dict, key: str) -> str:
    items = counts.get(key) or {}
    return ", ".join(f"{k} {v}" for k, v in items.items()) or "none"


def _per_layer(linemap) -> dict:
    import numpy as np

    names, counts = np.unique(linemap.layer.astype(str), return_counts=True)
    return dict(zip(names.tolist(), counts.tolist()))


def _summary_lines(plan, report, linemap, units_report, height):
    c, o = report.cleanup, report.orientation
    x0, y0, x1, y1 = linemap.extents() if len(linemap) else report.extents
    lines = [
        f"read      {_counts_line(plan.counts, 'read')}",
        f"skipped   {_counts_line(plan.counts, 'skipped')}",
    ]
    if plan.counts.get("recovered"):  # a damaged DXF read with ezdxf.recover
        lines.append(f"repaired  {_counts_line(plan.counts, 'recovered')}")
    if plan.counts.get("excluded"):
        lines.append(f"excluded  {_counts_line(plan.counts, 'excluded')} (deselected layers)")
    lines += [
        f"units     {plan.units} (from {plan.units_source}), {plan.scale:g} m per unit",
        f"clean-up  {c.before} -> {c.after} segments: {c.dropped_short} short dropped, "
        f"{c.snapped_endpoints} endpoints snapped, {c.merged} merged",
        "orient    " + ", ".join(f"{k} {v}" for k, v in o.faces.items())
        + f" faces; {o.inside_solid} pieces inside solids; "
        f"{100 * o.one_sided_share:.0f}% of face length one-sided",
        f"lines     {len(linemap)} out" + (f" at height {height:g} m" if height is not None else "")
        + " (by layer: " + ", ".join(f"{k}: {v}" for k, v in _per_layer(linemap).items()) + ")",
        f"extents   x {x0:.2f}..{x1:.2f} m, y {y0:.2f}..{y1:.2f} m "
        f"({x1 - x0:.2f} x {y1 - y0:.2f} m)",
    ]
    if units_report is not None and not units_report.plausible:
        lines += [f"warning   {m}" for m in units_report.messages]
    return lines


@click.command("convert")
@input_path("plan")
@output_option(help="Output line map (native JSON).")
@click.option("--layers", multiple=True, metavar="PAT",
              help="Glob of layers to keep (case-insensitive); repeat or comma-separate.")
@click.option("--layer-config", type=click.Path(dir_okay=False, path_type=Path), default=None,
              metavar="FILE", help="Layer config (TOML/YAML/JSON): include, heights, glass, sigma.")
@click.option("--units", default=None, metavar="U",
              help="Override the plan's unit: m, cm, mm, in or ft.")
@height_option
@click.option("--seed", "seeds", multiple=True, metavar="X,Y",
              help="Free-space point (metres) where geometry is ambiguous; repeatable.")
@click.option("--reader", default=None, metavar="NAME", help="Plan reader (default: by suffix).")
@quiet_option
@click.pass_obj
def command(state: CliState, plan: Path, output: Path, layers, layer_config, units, height,
            seeds, reader, quiet):
    """Convert a floor plan to an oriented line map (JSON)."""
    from ..convert import plan_to_linemap
    from ..io.mapjson import write_map
    from ..plausibility import check_units

    from ..io.outputs import OutputGuard

    guard = OutputGuard(inputs=[plan, layer_config], outputs={"-o": output}).check()
    seed_points = [parse_seed(s) for s in seeds]
    source = read_plan(state, plan, reader=reader, layers=layers, layer_config=layer_config,
                       units=units, quiet=quiet)
    units_report = check_units(source)
    linemap, report = plan_linemap(plan, source, seeds=seed_points or None)
    if height is not None:
        linemap = linemap.at_height(height)
        if not len(linemap):
            raise InputError(plan, f"no map line exists at height {height:g} m")
    with guard.staged() as tmp:
        write_map(linemap, tmp[output])
    console = stderr_console()
    lines = _summary_lines(source, report, linemap, units_report, height)
    if quiet:  # warnings are shown even when quiet
        lines = [line for line in lines if line.startswith("warning")]
    else:
        console.print(f"lfcs convert: {plan} -> {output}", markup=False, soft_wrap=True)
    for line in lines:
        console.print("  " + line, markup=False, soft_wrap=True)
    return 0
