"""Options and helpers shared by the commands (rasterio ``rio`` style)."""

from __future__ import annotations

import contextlib
from pathlib import Path

import click

from lfcs.errors import InputError

__all__ = ["CliState", "input_path", "output_option", "height_option", "quiet_option",
           "mcap_option", "stderr_console", "progress_bar", "ensure_output_dir", "parse_seed", "plan_reader",
           "read_plan", "plan_linemap", "FiniteFloat", "finite_floats", "pose_pairing_options",
           "executor_options", "ARGV_KEY", "command_line", "provenance", "remap_option",
           "stop_on_signals"]

#: Where the root command keeps the words it was called with (``click.Context.meta``).
ARGV_KEY = "lfcs.argv"


def command_line() -> list[str]:
    """The command line of this invocation, ``["lfcs", "audit", ...]``, for the reports.

    Recorded by the root group as it parses (so also under click's test
    runner); outside a command, just ``["lfcs"]``.
    """
    ctx = click.get_current_context(silent=True)
    argv = ctx.meta.get(ARGV_KEY) if ctx is not None else None
    return ["lfcs", *(argv or [])]


def provenance() -> dict:
    """``{"command": ..., "lfcs_version": ...}`` of this invocation, for the reports that
    record what wrote them (:data:`lfcs.io.results.reports.CommandLine`, ``LfcsVersion``)."""
    from lfcs import __version__

    return {"command": command_line(), "lfcs_version": __version__}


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
            from lfcs.plugins.manager import load_registries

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


class AliasedOption(click.Option):
    """An option with old names kept for existing command lines but not shown in the help
    (``old_names``): one name per concept in the help, nothing broken."""

    def __init__(self, *args, old_names: tuple = (), **kwargs):
        super().__init__(*args, **kwargs)
        self.old_names = tuple(old_names)

    def get_help_record(self, ctx):
        shown, self.opts = self.opts, [o for o in self.opts if o not in self.old_names]
        try:
            return super().get_help_record(ctx)
        finally:
            self.opts = shown


def renamed(*names, old: tuple, **kwargs):
    """``click.option(*names, ...)`` that also accepts the ``old`` names, unlisted."""
    decls = [n for n in names if n.startswith("-")]
    dest = [n for n in names if not n.startswith("-")]
    return click.option(*decls, *old, *dest, cls=AliasedOption, old_names=old, **kwargs)


def output_option(*names, required=True, help="Output file."):
    """An output file option (``-o/--output`` by default)."""
    names = names or ("-o", "--output")
    return click.option(*names, "output", type=click.Path(dir_okay=False, path_type=Path),
                        required=required, help=help)


class FiniteFloat(click.ParamType):
    """A float option that rejects ``nan``, ``inf`` and values out of ``[min, max]``.

    Parameters
    ----------
    min, max : float, optional
        Bounds (inclusive unless ``min_open`` / ``max_open``).
    unit : str
        Shown in the error message (``"m"``, ``"deg"``).
    """

    name = "number"

    def __init__(self, min=None, max=None, *, min_open=False, max_open=False, unit=""):
        self.min, self.max, self.min_open, self.max_open = min, max, min_open, max_open
        self.unit = f" {unit}" if unit else ""

    def _range(self) -> str:
        lo = "" if self.min is None else f"{self.min:g}{self.unit} {'<' if self.min_open else '<='} "
        hi = "" if self.max is None else f" {'<' if self.max_open else '<='} {self.max:g}{self.unit}"
        return f"{lo}x{hi}"

    def convert(self, value, param, ctx):
        import math

        if isinstance(value, float) and math.isfinite(value) and self._inside(value):
            return value
        try:
            number = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number", param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        if not self._inside(number):
            self.fail(f"{value!r} is out of range ({self._range()})", param, ctx)
        return number

    def _inside(self, x: float) -> bool:
        if self.min is not None and (x < self.min or (self.min_open and x == self.min)):
            return False
        return not (self.max is not None and (x > self.max or (self.max_open and x == self.max)))


def finite_floats(text: str, option: str, *, sep=",", count=None, kind=FiniteFloat()):
    """``"1,2.5"`` -> ``[1.0, 2.5]`` (each checked by ``kind``), or a one-line usage error.

    Parameters
    ----------
    text : str
        The option's value.
    option : str
        The option's name, for the message (``"--heights"``).
    sep : str or None
        Separator (``None``: whitespace).
    count : int, optional
        Required number of values.
    """
    parts = text.split(sep) if sep else text.split()
    values = []
    for part in parts:
        try:
            values.append(kind.convert(part.strip(), None, None))
        except click.BadParameter as exc:
            raise click.BadParameter(exc.message, param_hint=option) from None
    if not values:
        raise click.BadParameter(f"{text!r}: no value", param_hint=option)
    if count is not None and len(values) != count:
        raise click.BadParameter(f"{len(values)} values for {count}", param_hint=option)
    return values


#: Heights and other coordinates: finite, within 10 km of the origin.
COORDINATE = FiniteFloat(-1e4, 1e4, unit="m")

height_option = click.option(
    "--height", type=COORDINATE, default=None, metavar="H",
    help="Scanning-plane height in metres: keep only the faces that exist at H.")

quiet_option = click.option("-q", "--quiet", is_flag=True, help="No progress bar or summary.")
mcap_option = click.option(
    "--mcap", "mcap_path", default=None, type=click.Path(dir_okay=False, path_type=Path),
    help="Also record the run for Foxglove: map, scans, lines, matches, poses, frames, "
         "statistics (MCAP; extra lfcs[mcap]; docs/mcap.md).")

remap_option = click.option(
    "--remap", "remaps", multiple=True, metavar="FROM:=TO",
    help="Rename a topic or a frame, e.g. /scan:=/front/scan or base_link:=base_footprint "
         "(repeatable; docs/ros2.md lists the names).")


@contextlib.contextmanager
def stop_on_signals(stop):
    """Call ``stop()`` on SIGINT or SIGTERM inside the block instead of raising, so that a
    long-running command ends its loop and completes its outputs; the old handlers return
    after the block."""
    import signal

    def handler(signum, frame):
        stop()

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def executor_options(command):
    """``--jobs N`` (local processes) and ``--scheduler ADDRESS`` (a Dask cluster, the
    ``lfcs[dask]`` extra) of a command whose tasks go through :mod:`lfcs.parallel`."""
    command = click.option(
        "--scheduler", default=None, metavar="ADDRESS",
        help="Run the tasks on this Dask distributed scheduler (tcp://host:8786; needs "
             "lfcs[dask]) instead of local processes.")(command)
    return click.option("--jobs", type=click.IntRange(1, 256), default=1, show_default=True,
                        help="Local worker processes.")(command)


def stderr_console():
    """A rich console on standard error."""
    from rich.console import Console

    return Console(stderr=True, highlight=False)


def ensure_output_dir(path: Path) -> None:
    """Fail with a clear error (exit 2) when an output cannot be written.

    Kept for plugin commands; new code declares inputs and outputs to
    :class:`lfcs.io.files.outputs.OutputGuard`, which also refuses an output that is an input.
    """
    from lfcs.io.files.outputs import check_writable

    check_writable(path)


def _rate_column(unit: str):
    from rich.progress import ProgressColumn
    from rich.text import Text

    class RateColumn(ProgressColumn):
        """Items per second (``-`` until known)."""

        def render(self, task):
            speed = task.finished_speed or task.speed
            return Text("-" if speed is None else f"{speed:,.0f} {unit}/s")

    return RateColumn()


@contextlib.contextmanager
def progress_bar(description: str, total: float | None, *, quiet: bool = False,
                 unit: str = "items"):
    """A rich progress bar on stderr (silent when ``quiet`` or not a terminal): done of
    ``total`` (when known), rate in ``unit`` per second, elapsed time and ETA.

    Yields a callable ``advance(n=1)``.
    """
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    console = stderr_console()
    disable = quiet or not console.is_terminal
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                  _rate_column(unit), TimeElapsedColumn(), TextColumn("ETA"),
                  TimeRemainingColumn(), console=console, disable=disable,
                  transient=True) as progress:
        task = progress.add_task(description, total=total)
        yield lambda n=1: progress.advance(task, n)


def scan_total(path, quiet: bool) -> int | None:
    """The scans of a log, for a progress total (``None``: not counted, or quiet)."""
    if quiet or not stderr_console().is_terminal:
        return None
    from lfcs.io.logs.counting import count_scans

    return count_scans(path)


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
              units=None, quiet=False, storey=None, heights=None, doors="open"):
    """Read a plan with the registered reader (progress bar on stderr).

    ``doors``: ``"open"`` (door symbols left out) or ``"closed"`` (closed leaves added).
    """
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
                                  progress=progress, storey=storey,
                                  heights=list(heights) if heights else None, doors=doors)
        plan = reader_obj.read(path, options)
    from lfcs.limits import check_extent

    check_extent(path, plan.segments)  # every plan reader, built-in or plugin
    return plan


def plan_linemap(path: Path, plan, seeds=None):
    """:func:`lfcs.mapping.convert.plan_to_linemap` with every error naming the plan file.

    The one conversion of ``convert``, ``audit`` (plans) and ``validate``, so
    the three give the same verdict and message on the same plan.
    """
    from lfcs.errors import GeometryError
    from lfcs.mapping.convert import plan_to_linemap

    try:
        return plan_to_linemap(plan, seeds=seeds)
    except GeometryError as exc:
        raise InputError(path, str(exc)) from None
    except InputError as exc:
        if exc.path is None:
            raise InputError(path, exc.problem) from None
        raise


def pose_pairing_options(command):
    """``--match``, ``--poses-offset``, ``--tolerance``: how ``--poses`` pairs with LOG's scans
    (``lfcs build-map``, ``lfcs fit-motion``)."""
    options = [
        click.option("--match", type=click.Choice(["auto", "time", "ranges"]), default="auto",
                     show_default=True,
                     help="Pair --poses with LOG's scans by time or by identical ranges; auto: "
                          "a log by whichever pairs more scans (time on a tie), a CSV by time."),
        click.option("--poses-offset", type=FiniteFloat(-1e10, 1e10, unit="s"), default=0.0,
                     show_default=True, metavar="S",
                     help="Seconds added to --poses stamps to put them on LOG's clock."),
        click.option("--tolerance", type=FiniteFloat(0, 3600, unit="s"), default=0.01,
                     show_default=True, metavar="S",
                     help="Largest time difference when pairing by time, seconds."),
    ]
    for option in reversed(options):
        command = option(command)
    return command


strict_units_option = click.option(
    "--strict-units", is_flag=True,
    help="Refuse (exit 2) a plan whose declared unit gives an implausible building, "
         "naming the likely unit, instead of warning.")


def check_plan_units(path: Path, plan, strict: bool):
    """:func:`lfcs.mapping.plausibility.check_units` of ``plan``; under ``strict`` an
    implausible unit is an :class:`InputError` naming the fix (``--units U``)."""
    from lfcs.mapping.plausibility import check_units

    report = check_units(plan)
    if strict and not report.plausible:
        raise InputError(path, f"--strict-units: {report.messages[-1]}")
    return report
