"""The ``lfcs signoff`` report (JSON and CSV), a pydantic model with a published schema
(``schemas/lfcs-signoff.v2.schema.json``)."""

from __future__ import annotations

import csv
import io
from typing import Literal, Optional

from pydantic import Field

from lfcs.io.results.reports import CommandLine, LfcsVersion
from lfcs.models import StrictModel

__all__ = ["SignoffSetup", "SignoffRow", "SignoffReport", "signoff_csv"]


class SignoffSetup(StrictModel):
    """What was simulated."""

    map: str = Field(description="the map or plan")
    heights_m: list[float] = Field(description="laser heights, metres")
    people: list[int] = Field(description="people walking at once, per crowd")
    runs: int = Field(ge=1, description="walks per crowd (seeds seed .. seed + runs - 1)")
    seconds: float = Field(gt=0, description="duration of each walk, seconds")
    seed: int = Field(ge=0)
    clutter_per_100m2: float = Field(ge=0, description="unmapped boxes per 100 m² of free space")
    off_threshold_m: float = Field(gt=0, description="a scan is off when its position "
                                                     "error exceeds this, metres")
    laser: str = Field(description="the laser on every height")
    route: str


class SignoffRow(StrictModel):
    """One laser height and crowd, over every scan of every run."""

    height_m: float
    people: int = Field(ge=0)
    people_per_100m2: float = Field(ge=0, description="people per 100 m² of free space")
    runs: int = Field(ge=0)
    scans: int = Field(ge=0)
    mean_position_m: float = Field(ge=0, description="mean position error, metres")
    max_position_m: float = Field(ge=0, description="largest position error, metres")
    mean_heading_deg: float = Field(ge=0, description="mean |heading error|, degrees")
    max_heading_deg: float = Field(ge=0, description="largest |heading error|, degrees")
    matched_per_scan: float = Field(ge=0, description="map lines matched per scan")
    lost_s: float = Field(ge=0, description="time flagged lost by the filter, seconds "
                                            "(all runs)")
    lost_fraction: float = Field(ge=0, le=1)
    off_s: float = Field(ge=0, description="time with a position error above the "
                                           "threshold, seconds (all runs)")
    off_fraction: float = Field(ge=0, le=1)


class SignoffReport(StrictModel):
    """What ``lfcs signoff --json`` writes.

    Version 2 added ``command`` and ``lfcs_version``.
    """

    format: Literal["lfcs-signoff"] = "lfcs-signoff"
    version: Literal[2] = 2
    command: CommandLine
    lfcs_version: LfcsVersion = None
    setup: SignoffSetup
    rows: list[SignoffRow]
    best_height_m: Optional[float] = Field(None, description="the height with the least "
                                                             "off time, then mean error, in "
                                                             "the densest crowd")


def signoff_csv(report: SignoffReport) -> str:
    """The rows as CSV text (header = the row fields)."""
    out = io.StringIO()
    names = list(SignoffRow.model_fields)
    writer = csv.DictWriter(out, fieldnames=names, lineterminator="\n")
    writer.writeheader()
    for row in report.rows:
        writer.writerow(row.model_dump())
    return out.getvalue()
