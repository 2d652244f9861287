"""``lfcs layers PLAN``: what each layer of a plan holds, and the role it suggests.

Prints one line per layer (role, entities by type, blocks inserted, door
symbols, total length and extent in metres); ``--json FILE`` writes the same
as JSON (schema ``schemas/lfcs-plan-layers.v1.schema.json``); ``--write-config
FILE`` writes a layer config (TOML) with the heights of each role, for
``lfcs convert --layer-config`` (edit it: roles are suggestions).
"""

from __future__ import annotations

from pathlib import Path

import click

from lfcs.cli.options import CliState, input_path, plan_reader, quiet_option, read_plan

__all__ = ["command", "layer_config_text"]


_WHY = {"name": "by name", "code": "by code", "geometry": "by geometry",
        "none": "name not recognised"}


def _describe(row: dict) -> str:
    ents = ", ".join(f"{k} {v}" for k, v in row["entities"].items()) or "no entities"
    blocks = ", ".join(f"{k} x{v}" for k, v in row["blocks"].items())
    doors = f"; {row['door_symbols']} door symbol(s)" if row["door_symbols"] else ""
    w, h = row["extent_m"]
    return (f"{row['name']}: {row['role']} ({_WHY[row['role_from']]}); {ents}"
            + (f"; blocks {blocks}" if blocks else "") + doors
            + f"; {row['length_m']:.2f} m of lines, {w:.2f} x {h:.2f} m")


_HEADER = """\
Layer config of {source}, written by `lfcs layers --write-config` from its layers.
Roles are suggestions: check them against `lfcs layers` (what each layer holds) and edit.
Heights in metres: walls 0-{storey:g} m; windows and glass 0-{storey:g} m, transparent;
furniture 0-{furniture:g} m; doors are openings (their symbols are left out at every
height; `lfcs convert --doors closed` shuts them); annotation is left out; a layer of
unknown role is read as drawn (all heights): give it a role or `include = false`."""


def layer_config_text(source, rows) -> str:
    """The TOML layer config of ``--write-config`` for the inventory ``rows``."""
    from lfcs.mapping.layers import format_layer_config, glob_escape
    from lfcs.mapping.roles import FURNITURE_HEIGHT, STOREY_HEIGHT, rule_for_role

    rules = [({"pattern": glob_escape(row["name"]), **rule_for_role(row["role"])},
              f"{row['name']}: {row['role']} ({_WHY[row['role_from']]}); "
              f"{_holds(row)}") for row in rows]
    header = _HEADER.format(source=Path(str(source)).name, storey=STOREY_HEIGHT,
                            furniture=FURNITURE_HEIGHT)
    return format_layer_config(rules, header=header)


def _holds(row: dict) -> str:
    ents = ", ".join(f"{k} {v}" for k, v in row["entities"].items()) or "no entities"
    return f"{ents}; {row['length_m']:.1f} m of lines"


def _inventory(state: CliState, plan: Path, reader, units) -> dict:
    reader_obj = plan_reader(state, plan, reader)
    if hasattr(reader_obj, "layer_inventory"):  # the DXF reader: entities and blocks too
        return reader_obj.layer_inventory(plan, units=units)
    from lfcs.io.plans.layer_inventory import plan_layer_inventory

    return plan_layer_inventory(read_plan(state, plan, reader=reader, units=units, quiet=True))


@click.command("layers")
@input_path("plan")
@click.option("--json", "json_out", type=click.Path(dir_okay=False, path_type=Path),
              default=None, metavar="FILE", help="Write the layers as JSON.")
@click.option("--write-config", "config_out", type=click.Path(dir_okay=False, path_type=Path),
              default=None, metavar="FILE",
              help="Write a layer config (TOML) with each role's heights, for convert "
                   "--layer-config.")
@click.option("--units", default=None, metavar="U",
              help="Override the plan's unit: m, cm, mm, in or ft.")
@click.option("--reader", default=None, metavar="NAME", help="Plan reader (default: by suffix).")
@quiet_option
@click.pass_obj
def command(state: CliState, plan: Path, json_out, config_out, units, reader, quiet):
    """List the layers of PLAN (DXF, segments JSON, IFC) with their suggested roles."""
    from lfcs.io.files.atomic import atomic_write_text
    from lfcs.io.files.jsonfile import dump_json
    from lfcs.io.files.outputs import OutputGuard
    from lfcs.io.results.layers_json import layers_document

    guard = OutputGuard(inputs=[plan], outputs={"--json": json_out,
                                                "--write-config": config_out}).check()
    inventory = _inventory(state, plan, reader, units)
    doc = layers_document(plan, inventory)
    with guard.staged() as tmp:
        if json_out is not None:
            atomic_write_text(tmp[json_out], dump_json(doc))
        if config_out is not None:
            atomic_write_text(tmp[config_out], layer_config_text(plan, inventory["layers"]))
    if not quiet:
        click.echo(f"{plan}: {len(doc['layers'])} layer(s), units {doc['units']} "
                   f"(from {doc['units_source']})")
        for row in doc["layers"]:
            click.echo("  " + _describe(row))
    return 0
