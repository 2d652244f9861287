"""``lfcs audit``: where in the building is the pose observable, at which laser height?

MAP is a native line map (``lfcs-map`` JSON) or a floor plan read by the
plan reader registered for its suffix and converted with
:func:`lfcs.mapping.convert.plan_to_linemap`.  Writes the JSON report (``--json``),
optionally the GeoJSON zones and the heatmap PNG (with ``--compare-heights``,
one per height, named by it: ``HEATMAP.<h>m.png``), all atomically.  Exit 1
when ``--require-observable F`` is not met, 2 on bad input.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import click

from lfcs.audit.envelope import DEFAULT_DOOR_GAP
from lfcs.cli.options import (COORDINATE, CliState, FiniteFloat, executor_options,
                              finite_floats, height_option, input_path, progress_bar,
                              quiet_option, renamed, stderr_console, strict_units_option)
from lfcs.errors import InputError
from lfcs.io.files.textfile import is_number
from lfcs.mapping.rooms import DEFAULT_ROOM_GAP

__all__ = ["command", "load_audit_map"]


class _FloatList(click.Option):
    """An option taking one or more numbers: ``--compare-heights 0.3 2.0``."""

    def add_to_parser(self, parser, ctx):
        super().add_to_parser(parser, ctx)
        for name in self.opts:
            opt = parser._long_opt.get(name) or parser._short_opt.get(name)
            original = opt.process

            def process(value, state, original=original):
                values = [value]
                while state.rargs and is_number(state.rargs[0]):
                    values.append(state.rargs.pop(0))
                original(" ".join(values), state)

            opt.process = process


def _heights(text: str | None):
    if text is None:
        return None
    return sorted(set(finite_floats(text, "--compare-heights", sep=None, kind=COORDINATE)))


def load_audit_map(state: CliState, path: Path, *, layer_config=None, reader=None, seeds=(),
                   quiet=True, storey=None, heights=None, strict_units=False, notes=None):
    """A :class:`~lfcs.linemap.LineMap` from a native map or a plan file (``storey``: of a
    building model, which any other file refuses); a plan's unit is checked
    (:func:`~lfcs.cli.options.check_plan_units`: an error under ``strict_units``,
    else a warning appended to ``notes``)."""
    if not path.exists():
        raise InputError(path, "no such file")
    if path.is_dir():
        raise InputError(path, "is a directory, expected a map or plan file")
    if reader is None and path.suffix.lower() == ".json":
        from lfcs.io.files.jsonfile import load_json
        from lfcs.io.maps.mapjson import is_map_document, map_from_data

        data = load_json(path)  # parsed once: detection and reading
        if is_map_document(data):
            _no_storey(path, storey, {})
            return map_from_data(data, path)
    from lfcs.cli.options import check_plan_units, plan_linemap, read_plan

    plan = read_plan(state, path, reader=reader, layer_config=layer_config, quiet=quiet,
                     storey=storey, heights=heights)
    _no_storey(path, storey, plan.counts)
    units = check_plan_units(path, plan, strict_units)
    if not units.plausible and notes is not None:  # the report's warnings, shown even with -q
        notes.append(units.messages[-1])
    linemap, _ = plan_linemap(path, plan, seeds=list(seeds) or None)
    return linemap.with_meta(source=str(path))


def _no_storey(path, storey, counts) -> None:
    if storey is not None and not counts.get("storey"):
        raise InputError(path, "--storey applies to building models (IFC) only")


def _run_height(linemap, sensor, options, resolution, seeds, space, executor, quiet, path,
                area=None, n_heights=1):
    """Audit one height; returns the result and the rooms reported (IFC spaces or derived)."""
    from lfcs.audit import audit, free_space
    from lfcs.audit.area_coverage import check_audit_memory, check_cell_count
    from lfcs.mapping.rooms import rooms_region

    plane = linemap.at_height(sensor.height)
    if not len(plane):
        raise InputError(path, f"no map line exists at height {sensor.height:g} m")
    rooms = linemap.meta.get("rooms") or None  # IFC spaces: the free space is the rooms
    source = linemap
    if area is None and rooms:
        area, source = rooms_region(rooms), plane
    bounds = linemap.extents() if area is None else _bounds(area)
    check_cell_count(bounds, resolution, path)  # before any geometry: a wrong unit is refused
    try:
        free = free_space(source, seeds=list(seeds) or None, polygon=area,
                          **{k: space[k] for k in ("door_gap", "clearance", "outdoors")})
        cells = free.cells(resolution)
    except InputError as exc:  # the cell limit: name the map
        raise InputError(path, exc.problem) from None
    if not len(cells):
        raise InputError(path, f"no free-space cell at resolution {resolution:g} m "
                               f"and height {sensor.height:g} m")
    check_audit_memory(len(cells) * n_heights, sensor.n_headings, path)
    with progress_bar(f"audit at {sensor.height:g} m", len(cells), quiet=quiet) as advance:
        result = audit(linemap, sensor, options, resolution=resolution, cells=cells,
                       jobs=executor[0], scheduler=executor[1], progress=advance)
    return replace(result, free=free), rooms or _derived_rooms(linemap, free, space["room_gap"])


#: Rooms are parted by the faces that exist at this height (walls, glass; not desks), metres.
ROOM_HEIGHT = 2.0


def _derived_rooms(linemap, free, room_gap):
    """Rooms of a plan without spaces: its inside cut at the doors, named from its labels."""
    import numpy as np
    import shapely

    from lfcs.audit.freespace import solid_polygons
    from lfcs.mapping.rooms import derive_rooms

    walls = linemap.at_height(ROOM_HEIGHT)
    walls = walls if len(walls) else linemap
    # furniture: the solids that do not stand at the rooms' height (desks); they cut no room
    furniture = shapely.intersection(
        shapely.difference(free.solids, shapely.union_all(solid_polygons(walls))), free.region)
    rooms = derive_rooms(shapely.difference(free.region, free.solids),
                         np.stack([walls.start, walls.end], axis=1),
                         linemap.meta.get("labels") or (), room_gap=room_gap,
                         furniture=furniture)
    # one unnamed room is the whole inside: nothing to report per room
    return rooms if len(rooms) > 1 or (rooms and rooms[0]["name"] != "room 1") else None


def _bounds(area):
    import shapely

    return shapely.bounds(area) if isinstance(area, shapely.Geometry) else \
        shapely.bounds(shapely.multipoints(area))


@click.command("audit")
@input_path("map_path", metavar="MAP")
@height_option
@click.option("--resolution", type=FiniteFloat(0.01, 100, unit="m"), default=0.25, show_default=True,
              metavar="R", help="Cell pitch, metres.")
@renamed("--range-max", "max_range", old=("--max-range",), type=FiniteFloat(0.1, 1000, unit="m"),
         default=10.0, show_default=True,
              metavar="R", help="Sensor maximum range, metres.")
@renamed("--fov-deg", "fov", old=("--fov",), type=FiniteFloat(1, 360, unit="deg"), default=360.0,
         show_default=True,
              metavar="DEG", help="Field of view, degrees.")
@renamed("--beam-step-deg", "beam_step", old=("--beam-step",),
         type=FiniteFloat(0.05, 10, unit="deg"), default=0.5,
              show_default=True, metavar="DEG", help="Angular resolution of the beams, degrees.")
@click.option("--headings", type=click.IntRange(1, 360), default=None, metavar="N",
              help="Headings tested (default 1 for 360 deg, else 8).")
@click.option("-o", "--output", "--json", "json_path", type=click.Path(dir_okay=False, path_type=Path),
              required=True, metavar="REPORT.json", help="JSON report to write.")
@click.option("--png", "png_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, metavar="HEATMAP.png", help="Heatmap of the smallest eigenvalue.")
@click.option("--geojson", "geojson_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, metavar="ZONES.geojson", help="Degenerate and blind zones.")
@click.option("--require-observable", type=FiniteFloat(0, 1), default=None, metavar="F",
              help="Exit 1 when the observable fraction is below F.")
@click.option("--compare-heights", cls=_FloatList, default=None, metavar="H1 H2 ...",
              help="Audit several heights; the report is of the best one.")
@renamed("--min-angle-deg", "min_angle", old=("--min-angle",), type=FiniteFloat(0.1, 90, unit="deg"),
         default=15.0, show_default=True, metavar="DEG",
         help="Least angle between two lines for observability, degrees.")
@click.option("--map-covariance", is_flag=True,
              help="Add the map lines' own covariance to the sensor's (as the EKF does).")
@click.option("--layer-config", type=click.Path(dir_okay=False, path_type=Path), default=None,
              metavar="FILE", help="Layer config for plans (heights, glass).")
@click.option("--seed", "seeds", multiple=True, metavar="X,Y",
              help="Free-space point (metres) selecting the spaces to audit; repeatable.")
@click.option("--area", "area_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None, metavar="FILE.geojson",
              help="Audit exactly this (multi)polygon, map coordinates (minus solids).")
@click.option("--door-gap", type=FiniteFloat(0, 100, unit="m"), default=DEFAULT_DOOR_GAP,
              show_default=True, metavar="M",
              help="Widest opening (door, window) closed to tell the inside from outdoors, metres.")
@click.option("--outdoors", is_flag=True,
              help="Also audit the outdoor floor bounded on most sides (a court, an L's notch, "
                   "a podium between free-standing walls).")
@click.option("--room-gap", type=FiniteFloat(0, 100, unit="m"), default=DEFAULT_ROOM_GAP,
              show_default=True, metavar="M",
              help="Widest door closed to part rooms (plans without spaces), metres.")
@click.option("--clearance", type=FiniteFloat(0, 100, unit="m"), default=0.25, show_default=True,
              metavar="M", help="Robot radius: cells nearer a face are not audited, metres.")
@click.option("--reader", default=None, metavar="NAME", help="Plan reader (default: by suffix).")
@click.option("--storey", default=None, metavar="NAME|INDEX",
              help="Building models (IFC): the storey audited; its spaces are the free space.")
@strict_units_option
@executor_options
@quiet_option
@click.pass_obj
def command(state: CliState, map_path, height, resolution, max_range, fov, beam_step, headings,
            json_path, png_path, geojson_path, require_observable, compare_heights, min_angle,
            map_covariance, layer_config, seeds, area_path, door_gap, outdoors, room_gap,
            clearance, reader, storey, strict_units, jobs, scheduler, quiet):
    """Audit where the pose is observable from the map's lines (paper 4.3, 5).

    MAP is a native line map or a floor plan (converted on the fly).  The
    scanning plane is at --height (default 2.0 m) or at each of
    --compare-heights.  Exit 1 when --require-observable is not met.
    """
    from pydantic import ValidationError

    from lfcs.audit import AuditOptions, SensorModel
    from lfcs.cli.options import parse_seed
    from lfcs.parallel import check_executor_options
    from lfcs.models import format_validation_error

    check_executor_options(jobs, scheduler)
    heights = _heights(compare_heights) or [2.0 if height is None else height]
    guard = _guard(map_path, layer_config, json_path, png_path, geojson_path, heights, area_path)
    seed_points = [parse_seed(s) for s in seeds]
    area = _read_area(area_path)
    try:
        sensors = [SensorModel(height=h, max_range=max_range, fov_deg=fov,
                               resolution_deg=beam_step,
                               headings=None if fov >= 360 else headings) for h in heights]
    except ValidationError as exc:
        raise InputError(None, format_validation_error(exc)) from None
    options = AuditOptions(min_angle_deg=min_angle, map_covariance=map_covariance)
    notes: list[str] = []
    linemap = load_audit_map(state, map_path, layer_config=layer_config, reader=reader,
                             seeds=seed_points, quiet=quiet, storey=storey, heights=heights,
                             strict_units=strict_units, notes=notes)
    space = {"door_gap": door_gap, "clearance": clearance, "outdoors": outdoors,
             "room_gap": room_gap}
    runs = {s.height: _run_height(linemap, s, options, resolution, seed_points, space,
                                  (jobs, scheduler), quiet, map_path, area, len(sensors))
            for s in sensors}
    with guard.staged() as tmp:
        return _write(runs, map_path, json_path, png_path, geojson_path, require_observable,
                      quiet, len(linemap), tmp, notes)


def _heatmap_path(png_path: Path, height: float, compared: bool) -> Path:
    """``HEATMAP.png`` for one height; ``HEATMAP.<h>m.png`` for each compared height."""
    if not compared:
        return png_path
    return png_path.with_name(f"{png_path.stem}.{height:g}m{png_path.suffix}")


def _read_area(area_path):
    if area_path is None:
        return None
    from lfcs.io.plans.area import read_area

    if not area_path.exists():
        raise InputError(area_path, "no such file")
    return read_area(area_path)


def _guard(map_path, layer_config, json_path, png_path, geojson_path, heights, area_path=None):
    """Every output (each height's heatmap name included) checked against the inputs."""
    from lfcs.io.files.outputs import OutputGuard

    compared = len(heights) > 1
    guard = OutputGuard(inputs=[map_path, layer_config, area_path],
                        outputs={"--json": json_path, "--geojson": geojson_path,
                                 "--png": None if compared else png_path})
    if png_path is not None and compared:
        for h in heights:
            guard.add_output(_heatmap_path(png_path, h, compared=True), "--png")
    return guard.check()


def _write(runs, map_path, json_path, png_path, geojson_path, require, quiet, n_lines, tmp,
           notes=()):
    from lfcs.audit.report import compare_heights, zones_geojson
    from lfcs.io.results.audit_outputs import write_geojson, write_report
    from lfcs.io.figures.audit import write_heatmap

    info = {"source": str(map_path), "lines": n_lines}
    reports = {h: _with_rooms(r.report(map_info=info), r, rooms, notes)
               for h, (r, rooms) in runs.items()}
    comparison = compare_heights({h: rep["summary"] for h, rep in reports.items()})
    best = comparison["best_height"]
    report = _provenance(reports[best])
    if len(runs) > 1:
        report["comparison"] = comparison
        report["other_heights"] = [{"height": h, **{k: rep[k] for k in _HEIGHT_KEYS if k in rep}}
                                   for h, rep in reports.items() if h != best]
    write_report(report, tmp[json_path])
    if geojson_path is not None:
        features = [f for h, (r, _) in runs.items() for f in zones_geojson(
            r.cells, r.klass, r.resolution, properties={"height": h})["features"]]
        write_geojson({"type": "FeatureCollection", "features": features}, tmp[geojson_path])
    if png_path is not None:
        for h, (r, _) in runs.items():
            target = tmp[_heatmap_path(png_path, h, len(runs) > 1)]
            s = reports[h]["summary"]
            write_heatmap(target, r.cells, r.per_cell["min_eigenvalue"],
                          r.per_cell["weak_direction"], r.klass, r.resolution, r.linemap,
                          unaudited=_unaudited(r),
                          title=f"{map_path.name} at {h:g} m: {100 * s['observable_fraction']:.1f}%"
                                f" observable, {100 * s['degenerate_fraction']:.1f}% degenerate, "
                                f"{100 * s['blind_fraction']:.1f}% blind\n"
                                f"{100 * s['coverage']:.0f}% of the free space audited")
    summary = report["summary"]
    for warning in report.get("warnings", []):  # even with -q: the report covers part only
        click.echo(f"lfcs audit: warning: {warning}", err=True)
    if not quiet:
        _print_summary(reports, comparison if len(runs) > 1 else None, json_path)
    if require is not None and summary["observable_fraction"] < require:
        click.echo(f"lfcs audit: observable fraction {summary['observable_fraction']:.3f} "
                   f"is below the required {require:g}", err=True)
        return 1
    return 0


#: What ``other_heights`` keeps of each other height's report.
_HEIGHT_KEYS = ("summary", "worst_cells", "warnings", "rooms", "faces", "per_cell")


def _provenance(report: dict) -> dict:
    """The report with the command line and lfcs version after its format fields."""
    from lfcs.cli.options import provenance

    head = {k: report.pop(k) for k in ("$schema", "format", "version")}
    return {**head, **provenance(), **report}


def _unaudited(result):
    """The envelope's free cells left out of the audit (hatched in the heatmap)."""
    from lfcs.audit.area_coverage import unaudited_cells

    envelope_cells = result.envelope_cells
    if envelope_cells is None:
        return None
    return unaudited_cells(result.cells, envelope_cells, result.resolution)


def _with_rooms(report: dict, result, rooms, notes=()) -> dict:
    """The report with ``rooms`` (observable fraction per room: IFC spaces or derived) and the
    ``notes`` (a unit warning) first among its warnings."""
    from lfcs.audit.observability import OBSERVABLE
    from lfcs.mapping.rooms import per_room_fractions

    if rooms:
        report["rooms"] = per_room_fractions(rooms, result.cells, result.klass, OBSERVABLE)
    report["warnings"] = [*notes, *report.get("warnings", [])]
    return report


def _outdoor_note(summary: dict) -> str:
    outdoor = summary.get("outdoor_area_m2")
    return f"; {outdoor:g} m² outdoors left out" if outdoor else ""


def _print_summary(reports, comparison, json_path):
    console = stderr_console()
    for h, rep in reports.items():
        s = rep["summary"]
        console.print(f"lfcs audit: height {h:g} m: {s['cells']} cells, observable "
                      f"{100 * s['observable_fraction']:.1f}%, degenerate "
                      f"{100 * s['degenerate_fraction']:.1f}%, blind "
                      f"{100 * s['blind_fraction']:.1f}%; {s['audited_area_m2']:g} of "
                      f"{s['envelope_area_m2']:g} m² of free space audited "
                      f"({100 * s['coverage']:.1f}%)" + _outdoor_note(s), markup=False,
                      soft_wrap=True)
        rooms = [r for r in rep.get("rooms", ()) if r["cells"]]
        if rooms:
            console.print("  rooms: " + ", ".join(f"{r['name']} {100 * r['fraction']:.0f} %"
                                                  for r in rooms), markup=False, soft_wrap=True)
    if comparison is not None:
        console.print(f"lfcs audit: best {comparison['reason']}", markup=False, soft_wrap=True)
    console.print(f"lfcs audit: wrote {json_path}", markup=False)
