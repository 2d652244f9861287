"""The plain data of the deployment report: its inputs, sections, tables and figure
specifications, and the formatting of numbers as text (no files, no drawing).

:mod:`lfcs.report.assemble` and :mod:`lfcs.report.signoff` build these;
:mod:`lfcs.report.figures` and :mod:`lfcs.report.html` consume them.
"""

from __future__ import annotations

import math
import shlex
from dataclasses import dataclass, field

__all__ = ["InputFile", "FigureSpec", "Table", "Section", "DeploymentReport", "fmt", "pct",
           "command_text"]


@dataclass(frozen=True)
class InputFile:
    """One input of the report: ``audit``, ``evaluation``, ``trajectory`` or ``signoff``."""

    path: str
    kind: str
    sha256: str
    size: int = 0  # bytes
    command: tuple = ()  # the command line recorded in the file (empty: none recorded)
    lfcs_version: str | None = None


@dataclass(frozen=True)
class FigureSpec:
    """A figure to draw: ``kind`` selects the drawing, ``data`` holds its arrays."""

    key: str
    kind: str  # "heatmap", "zones", "rooms", "error", "track", "scores", "signoff"
    caption: str
    source: InputFile
    data: dict = field(default_factory=dict, compare=False)
    more_sources: tuple = ()  # further inputs drawn in the same figure

    @property
    def sources(self) -> tuple:
        """Every input the figure is drawn from."""
        return (self.source, *self.more_sources)


@dataclass(frozen=True)
class Table:
    """A table of text cells."""

    caption: str
    columns: tuple
    rows: tuple  # of tuples of str


@dataclass(frozen=True)
class Section:
    """One section: a title, paragraphs, then its figures and tables."""

    key: str
    title: str
    paragraphs: tuple = ()
    figures: tuple = ()
    tables: tuple = ()


@dataclass(frozen=True)
class DeploymentReport:
    """Everything the HTML shows, in order."""

    title: str
    lfcs_version: str
    command: str
    sections: tuple

    @property
    def figures(self) -> list:
        """Every figure, in the order shown."""
        return [f for s in self.sections for f in s.figures]


def fmt(value, digits: int = 3, unit: str = "") -> str:
    """A number as text (``—`` when missing or not finite)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    if isinstance(value, int) and not isinstance(value, bool):
        return f"{value:,}{unit}"
    return f"{float(value):.{digits}g}{unit}"


def pct(value) -> str:
    return "—" if value is None else f"{100 * float(value):.1f} %"


def command_text(command) -> str:
    """A recorded command line as one shell-quoted string (``not recorded`` when empty)."""
    return shlex.join(command) if command else "not recorded in the file"
