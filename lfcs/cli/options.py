"""Options and helpers shared by the commands (rasterio ``rio`` style)."""

from __future__ import annotations

import contextlib
from pathlib import Path

import click

from lfcs.errors import InputError

__all__ = ["CliState", "input_path", "output_option", "height_option", "quiet_option",
           "stderr_console", "progress_bar", "ensure_output_dir", "parse_seed", "plan_reader",
           "read_plan"]


class CliState:
    """Per-invocation state: the plugin manager and, lazily, the registries.

    ``warn(message)`` is told about plugins skipped while the registries load
    (``None``: say nothing, as ``lfcs plugins`` lists them itself).
    """

    def __init__(self, pm, warn=None):
        self.pm = pm
        self.warn = warn
        self._registries = None

    @property
    def registries(self):
        """All component registries (loaded on first use)."""
        if self._registries is None:
            from lfcs.plugins import load_registries

            self._registries = load_registries(self.pm)
            if self.warn is not None:
                self._warn_about(self._registries)
        return self._registries

    def _warn_about(self, regs) -> None:
        for name, reason in sorted(regs.broken.items()):
            self.warn(f"plugin {name!r} skipped: {reason} (block it with --block {name})")
        seen = set().union(*(registry.blocked_seen for _, registry in regs.items()))
        for plugin, component in sorted(set(self.pm.blocked_components) - seen):
            self.warn(f"--block {plugin}:{component}: plugin {plugin!r} registers no "
                      f"component {component!r}")


def input_path(name: str = "path", **kwargs):
    """A file argument; existence is checked by the reader (one-line InputError)."""
    return click.argument(name, type=click.Path(dir_okay=True, path_type=Path), **kwargs)


def output_option(*names, required=True, help="Output file."):
    """An output file option (``-o/--output`` by default)."""
    names = names or ("-o", "--output")
    return click.option(*names, "output", type=click.Path(dir_okay=False, path_type=Path),
                        required=required, help=help)


height_option = click.option(
    "--height", type=float, default=None, metavar="H",
    help="Scanning-plane height in metres: keep only the faces that exist at H.")

quiet_option = click.option("-q", "--quiet", is_flag=True, help="No progress bar or summary.")


def stderr_console():
    """A rich console on standard error."""
    from rich.console import Console

    return Console(stderr=True, highlight=False)


def ensure_output_dir(path: Path) -> None:
    """Fail with a clear error (exit 2) when an output's directory does not exist."""
    from lfcs.errors import InputError

    parent = Path(path).parent
    if not parent.exists():
        raise InputError(path, f"output directory {str(parent)!r} does not exist")
    if Path(path).is_dir():
        raise InputError(path, "output path is a directory")


@contextlib.contextmanager
def progress_bar(description: str, total: float | None, *, quiet: bool = False):
    """A rich progress bar on stderr (silent when ``quiet`` or not a terminal).

    Yields a callable ``advance(n=1)``.
    """
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    console = stderr_console()
    disable = quiet or not console.is_terminal
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeRemainingColumn(), console=console, disable=disable,
                  transient=True) as progress:
        task = progress.add_task(description, total=total)
        yield lambda n=1: progress.advance(task, n)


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
    """The plan reader registered for ``path`` (or the one called ``name``)."""
    registry = state.registries.plan_readers
    spec = registry.for_file(path, name, hint="choose one with --reader")
    return registry.create(spec.name)


def read_plan(state: CliState, path: Path, *, reader=None, layers=(), layer_config=None,
              units=None, quiet=False):
    """Read a plan with the registered reader (progress bar on stderr)."""
    from lfcs.mapping.layers import read_layer_config
    from lfcs.mapping.plan import PlanReadOptions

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
        return reader_obj.read(path, options)
