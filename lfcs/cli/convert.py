"""``lfcs convert``: a floor plan (DXF, segments JSON, any plan-reader plugin) to a line map.

Reads PLAN with the plan reader registered for its suffix (or ``--reader``),
checks that its unit gives a plausible building, cleans, orients and gives
covariances to every face (:func:`lfcs.mapping.convert.plan_to_linemap`) and writes
the native JSON map atomically.  A summary goes to standard error.
"""

from __future__ import annotations

from pathlib import Path

import click

from lfcs.cli.options import (COORDINATE, CliState, check_plan_units, finite_floats, height_option,
                              input_path, output_option, parse_seed, plan_linemap, quiet_option,
                              read_plan, stderr_console, strict_units_option)
from lfcs.errors import InputError

__all__ = ["command"]


def _counts_line(counts: dict, key: str) -> str:
    items = counts.get(key) or {}
    return ", ".join(f"{k} {v}" for k, v in items.items()) or "none"


def _per_layer(linemap) -> dict:
    import numpy as np

    names, counts = np.unique(linemap.layer.astype(str), return_counts=True)
    return dict(zip(names.tolist(), counts.tolist()))


def _doorway_note(door_counts: dict) -> str:
    """What became of the doorways: shut, or open (and the wall lines cut through them)."""
    if door_counts.get("closed"):
        return f"; {door_counts['closed']} closed leaves added (0-2.1 m)"
    cut = door_counts.get("cut_segments")
    return (f"; {cut} wall segment(s) drawn through {door_counts['cut_doorways']} doorway(s) "
            f"cut there ({door_counts['cut_m']:.2f} m)" if cut else "") + " (doorways open)"


def _summary_lines(plan, report, linemap, units_report, height):
    c, o = report.cleanup, report.orientation
    x0, y0, x1, y1 = linemap.extents() if len(linemap) else report.extents
    lines = [
        f"read      {_counts_line(plan.counts, 'read')}",
        f"skipped   {_counts_line(plan.counts, 'skipped')}",
    ]
    if plan.counts.get("recovered"):  # a damaged DXF read with ezdxf.recover
        lines.append(f"repaired  {_counts_line(plan.counts, 'recovered')}")
    if plan.counts.get("storey"):  # a building model
        lines.append(f"storey    {plan.counts['storey']}")
    door_counts = plan.counts.get("doors") or {}
    if door_counts.get("swings") or door_counts.get("symbol_segments"):
        lines.append(f"doors     {door_counts['swings']} door swing(s); "
                     f"{door_counts['symbol_segments']} segments of door symbols left out"
                     + _doorway_note(door_counts))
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
@click.option("--storey", default=None, metavar="NAME|INDEX",
              help="Building models (IFC): the storey, by name or index (default: ground).")
@click.option("--heights", "heights_text", default=None, metavar="H1,H2,...",
              help="Building models (IFC): scanning heights above the storey floor, metres "
                   "(default 0.3,1.0,2.0); each face keeps its true height interval.")
@click.option("--doors", type=click.Choice(["open", "closed"]), default="open",
              show_default=True,
              help="Door symbols (swings, leaves, door blocks, layers of role doors): left "
                   "out, doorways open; or closed, a leaf across each doorway (0-2.1 m).")
@strict_units_option
@quiet_option
@click.pass_obj
def command(state: CliState, plan: Path, output: Path, layers, layer_config, units, height,
            seeds, reader, storey, heights_text, doors, strict_units,
            quiet):
    """Convert a floor plan to an oriented line map (JSON)."""
    from lfcs.io.maps.mapjson import write_map
    from lfcs.io.files.outputs import OutputGuard

    guard = OutputGuard(inputs=[plan, layer_config], outputs={"-o": output}).check()
    seed_points = [parse_seed(s) for s in seeds]
    heights = finite_floats(heights_text, "--heights", kind=COORDINATE) if heights_text else None
    if height is not None:
        heights = sorted(set((heights or []) + [height]))
    source = read_plan(state, plan, reader=reader, layers=layers, layer_config=layer_config,
                       units=units, quiet=quiet, storey=storey, heights=heights, doors=doors)
    if (storey is not None or heights_text) and not source.counts.get("storey"):
        raise InputError(plan, "--storey and --heights apply to building models (IFC) only")
    units_report = check_plan_units(plan, source, strict_units)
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
