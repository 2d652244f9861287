"""``lfcs plugins``: list each plugin, its distribution and what it provides.

Plugins are the ``lfcs`` entry points of every installed distribution (the
built-ins included).  Blocked ones (``--block NAME`` here, ``lfcs --block
NAME``, or ``LFCS_BLOCK_PLUGINS=a,b``) are listed and marked blocked.
"""

from __future__ import annotations

import json

import click

__all__ = ["command", "plugin_table", "component_details"]

#: Extension points in display order: (registry attribute, label).
KINDS = (("plan_readers", "plan readers"), ("log_readers", "log readers"),
         ("scan_filters", "scan filters"), ("extractors", "extractors"),
         ("matchers", "matchers"), ("gates", "gates"), ("motion_models", "motion models"))


def _commands_by_plugin(pm, broken: dict) -> dict[str, list[str]]:
    """Plugin name -> names of the CLI commands its hook adds (on a scratch group)."""
    out = {}
    for impl in pm.hook.lfcs_register_commands.get_hookimpls():
        scratch = click.Group("scratch")
        try:
            impl.function(cli=scratch)
        except Exception as exc:
            broken.setdefault(impl.plugin_name, f"lfcs_register_commands raised "
                                                f"{type(exc).__name__}: {exc}")
            continue
        out[impl.plugin_name] = sorted(scratch.commands)
    return out


def plugin_table(pm) -> list[dict]:
    """One row per plugin: name, distribution, blocked, broken (reason or null), provides.

    Parameters
    ----------
    pm : lfcs.plugins.manager.LfcsPluginManager
        From :func:`lfcs.plugins.manager.get_plugin_manager`.
    """
    from lfcs.plugins.manager import load_registries

    registries = load_registries(pm)
    broken = {**pm.broken, **registries.broken}
    versions = pm.distributions  # built-ins and every entry point, blocked ones too
    commands = _commands_by_plugin(pm, broken)
    names = {n for n, plugin in pm.list_name_plugin() if plugin is not None or n in pm.distributions}
    names |= set(broken)
    blocked = {name for name, plugin in pm.list_name_plugin() if plugin is None}
    rows = []
    for name in sorted(names):
        provides = {}
        for attr, label in KINDS:
            found = [s.name for s in getattr(registries, attr) if s.plugin == name]
            if found:
                provides[label] = sorted(found)
        if commands.get(name) and name not in broken:
            provides["commands"] = commands[name]
        rows.append({"plugin": name, "distribution": versions.get(name, ""),
                     "blocked": name in blocked, "broken": broken.get(name),
                     "provides": provides})
    return rows


def _format(rows) -> str:
    width = max([len("plugin")] + [len(r["plugin"]) for r in rows])
    dwidth = max([len("distribution")] + [len(r["distribution"]) for r in rows])
    lines = [f"{'plugin':<{width}}  {'distribution':<{dwidth}}  provides"]
    for r in rows:
        what = "; ".join(f"{k}: {', '.join(v)}" for k, v in r["provides"].items())
        what = "blocked" if r["blocked"] else (what or "nothing")
        if r["broken"]:
            what = f"broken: {r['broken']}"
        lines.append(f"{r['plugin']:<{width}}  {r['distribution']:<{dwidth}}  {what}".rstrip())
    return "\n".join(lines)


def _default(field) -> str:
    from pydantic_core import PydanticUndefined

    if field.default is PydanticUndefined and field.default_factory is None:
        return "(required)"
    value = field.default_factory() if field.default_factory is not None else field.default
    return repr(value)


def component_details(registries) -> str:
    """Each component with its description and parameters (name = default: description)."""
    lines = []
    for attr, label in KINDS:
        specs = sorted(getattr(registries, attr), key=lambda s: s.name)
        if not specs:
            continue
        lines.append(f"\n{label}:")
        for spec in specs:
            suffixes = f" [{' '.join(spec.suffixes)}]" if spec.suffixes else ""
            head = f"  {spec.name} ({spec.plugin}){suffixes}: {spec.description}"
            lines.append(head.rstrip(": "))
            for key, field in spec.params.model_fields.items():
                doc = f"  {field.description}" if field.description else ""
                lines.append(f"      {key} = {_default(field)}{doc}")
    return "\n".join(lines)


@click.command("plugins")
@click.option("--block", "block", multiple=True, metavar="NAME",
              help="Do not load this plugin (repeatable; also LFCS_BLOCK_PLUGINS=a,b).")
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
@click.option("-v", "--verbose", is_flag=True,
              help="Also list every component with its description and parameters.")
@click.pass_obj
def command(state, block, as_json, verbose):
    """List the installed plugins, their distributions and what they provide."""
    from lfcs.plugins.manager import get_plugin_manager

    if block:  # on top of those blocked by ``lfcs --block`` / the environment
        already = [name for name, plugin in state.pm.list_name_plugin() if plugin is None]
        pm = get_plugin_manager(block=(*already, *block))
    else:
        pm = state.pm
    rows = plugin_table(pm)
    click.echo(json.dumps(rows, indent=2) if as_json else _format(rows))
    if verbose and not as_json:
        from lfcs.plugins.manager import load_registries

        click.echo(component_details(load_registries(pm)))
    return 0
