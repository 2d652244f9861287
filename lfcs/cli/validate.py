"""``lfcs validate FILE``: check a native map, a segments JSON plan, a layer config, a
pipeline config or a plan.

Prints ``OK: FILE: <kind>, <one-line summary>`` and exits 0, or prints the
one-line error and exits 2.  The kind is told by the content (JSON with
``lines`` -> map, with ``segments`` -> segments plan, with ``layer`` or
``defaults`` -> layer config; JSON, TOML or YAML whose top-level keys are
all pipeline sections (``[monitor]``, ``[recovery]``, ``[extractor]``...) ->
pipeline config, checked as ``lfcs run --config`` reads it, its components
created from the installed plugins; other TOML/YAML -> layer config) or, for
other suffixes, by the plan reader registered for it (DXF...).
"""

from __future__ import annotations

from pathlib import Path

import click

from lfcs.cli.options import CliState, input_path, strict_units_option
from lfcs.errors import InputError

__all__ = ["command", "detect_kind"]


def _is_pipeline(data) -> bool:
    """Whether parsed ``data`` is a pipeline config: a table with a pipeline section and no
    layer-config key (a misspelt key is then reported against the pipeline config)."""
    from lfcs.localization.config import PipelineConfig

    keys = set(data) if isinstance(data, dict) else set()
    return bool(keys & set(PipelineConfig.model_fields)) and not keys & {"layer", "defaults"}


def detect_kind(path: Path) -> str:
    """``"map"``, ``"segments"``, ``"layers"``, ``"pipeline"`` or ``"plan"`` (by suffix, then
    content)."""
    from lfcs.io.files.jsonfile import load_json, load_structured
    from lfcs.io.maps.mapjson import is_map_document

    suffix = path.suffix.lower()
    if suffix in (".toml", ".yaml", ".yml"):
        return "pipeline" if _is_pipeline(load_structured(path)) else "layers"
    if suffix != ".json":
        return "plan"
    data = load_json(path)
    if is_map_document(data):
        return "map"
    if isinstance(data, dict):
        if "segments" in data:
            return "segments"
        if "layer" in data or "defaults" in data:
            return "layers"
        if _is_pipeline(data):
            return "pipeline"
    raise InputError(path, "not an lfcs file: expected a JSON object with 'lines' (map), "
                           "'segments' (segments plan), 'layer'/'defaults' (layer config) or "
                           "pipeline sections such as 'monitor' (pipeline config)")


def _pipeline_summary(state: CliState, path: Path) -> str:
    """A pipeline config read as ``lfcs run --config`` reads it, its components created."""
    from lfcs.localization.config import build_components, load_config

    comps = build_components(load_config(path), state.registries, source=path)
    return (f"pipeline config: extractor {comps.extractor.name}, matcher {comps.matcher.name}, "
            f"gate {comps.gate.name}, motion {comps.motion.name}, "
            f"{len(comps.filters)} scan filter(s)")


def _summary(state: CliState, path: Path, kind: str, strict_units: bool = False) -> str:
    if kind == "map":
        from lfcs.io.maps.mapjson import read_map

        m = read_map(path)
        x0, y0, x1, y1 = m.extents()
        layers = sorted(set(m.layer.tolist()))
        ext = f", extents {x1 - x0:.2f} x {y1 - y0:.2f} m" if len(m) else ""
        return (f"lfcs map, {len(m)} lines ({int(m.two_sided.sum())} two-sided, "
                f"{int(m.transparent.sum())} transparent), layers {', '.join(layers) or 'none'}{ext}")
    if kind == "pipeline":
        return _pipeline_summary(state, path)
    if kind == "layers":
        from lfcs.mapping.layers import read_layer_config

        cfg = read_layer_config(path)
        return f"layer config, {len(cfg.rules)} rule(s): " + ", ".join(
            r.pattern for r in cfg.rules) if cfg.rules else "layer config, defaults only"
    from lfcs.cli.options import check_plan_units, plan_linemap, read_plan

    plan = read_plan(state, path, reader="segments-json" if kind == "segments" else None,
                     quiet=True)
    units_report = check_plan_units(path, plan, strict_units)
    linemap, report = plan_linemap(path, plan)  # every check convert makes, same messages
    pts = plan.segments.reshape(-1, 2)
    size = pts.max(0) - pts.min(0)
    what = "segments plan" if kind == "segments" else "plan"
    warning = "" if units_report.plausible else f"; warning: {units_report.messages[-1]}"
    if plan.counts.get("summary"):  # a building model: its structure first
        what = f"building model {plan.counts['summary']}; storey {plan.counts.get('storey')}:"
    return (f"{what}, {len(plan)} segments on {len(set(plan.layer.tolist()))} layer(s), "
            f"units {plan.units} (from {plan.units_source}), extents {size[0]:.2f} x {size[1]:.2f} m"
            f", {len(linemap)} map lines after clean-up ({report.cleanup.dropped_short} short "
            f"segment(s) dropped){warning}")


@click.command("validate")
@input_path("path", metavar="FILE")
@strict_units_option
@click.pass_obj
def command(state: CliState, path: Path, strict_units: bool):
    """Check FILE (map, segments JSON, layer or pipeline config, or plan); OK + summary or
    the error."""
    summary = _summary(state, path, detect_kind(path), strict_units)
    click.echo(f"OK: {path}: {summary}")
    return 0
