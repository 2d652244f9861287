"""Report file formats of ``lfcs unevenness`` and ``lfcs paper correcting-power``.

pydantic models at the file boundary (``extra="forbid"``), published as
``schemas/lfcs-unevenness.v1.schema.json`` and
``schemas/lfcs-correcting-power.v1.schema.json`` by :mod:`lfcs.io.schemas`.
"""

from __future__ import annotations

from typing import Annotated, Literal, Optional, Union

from pydantic import Field

from lfcs.models import StrictModel

__all__ = ["CommandLine", "LfcsVersion", "IndicatorSummary", "ScanIndicators", "UnevennessInput", "HeightRankEntry",
           "UpsilonTable", "UnevennessReport", "RecomputedTable", "CorrectingPowerSetup",
           "CorrectingPowerReport"]

#: The command line that wrote a report (``["lfcs", "audit", ...]``), of every report that
#: records its provenance (audit, evaluation, sign-off).
CommandLine = Annotated[list[str], Field(default_factory=list,
                                         description="the command line that wrote the report")]
#: The version of lfcs that wrote a report (``None`` when unknown).
LfcsVersion = Annotated[Optional[str], Field(description="version of lfcs that wrote it")]



# ------------------------------------------------------------------ unevenness
Num = Optional[float]


class IndicatorSummary(StrictModel):
    """Time statistics of one indicator (population variance); ``null`` when undefined."""

    mean: Num
    variance: Num
    std: Num
    count: int = Field(ge=0, description="scans where the indicator is defined")


class ScanIndicators(StrictModel):
    """One scan: time (s), U, P and C (m), Ra, Rq, Rt, Ry (m) and HSC (count)."""

    t: float
    U: Num
    P: Num
    C: Num
    Ra: Num
    Rq: Num
    Rt: Num
    Ry: Num
    HSC: Num


class UnevennessInput(StrictModel):
    """One SCANS file (one candidate height)."""

    path: str
    reader: str
    height: Num = Field(description="scanning height, metres, when given")
    summary: dict[Literal["U", "P", "C", "Ra", "Rq", "Rt", "Ry", "HSC"], IndicatorSummary]
    scans: list[ScanIndicators]


class HeightRankEntry(StrictModel):
    height: Union[float, str]
    rank: int = Field(ge=1)
    mean_U: Num
    variance_U: Num


class UpsilonTable(StrictModel):
    labels: list[Union[float, str]]
    values: list[list[Num]]
    definition: str


class UnevennessReport(StrictModel):
    """The JSON written by ``lfcs unevenness``."""

    window: Optional[int] = Field(description="beams per window, null for whole scans")
    invalid: Literal["bridge", "break"]
    inputs: list[UnevennessInput]
    ranking: Optional[list[HeightRankEntry]] = None
    upsilon: Optional[UpsilonTable] = None


# ------------------------------------------------------------- correcting power
class RecomputedTable(StrictModel):
    """One table: rows = line lengths (m), columns = ``"rho_max-rho_min"`` labels as printed."""

    rows: list[float]
    columns: list[str]
    values: list[list[float]] = Field(description="recomputed mean R_j/j1,j2 per cell")
    paper: list[list[float]] = Field(description="the values printed in the paper")
    max_abs_deviation: float = Field(ge=0)


class CorrectingPowerSetup(StrictModel):
    scan: str
    sigma_range_m: float
    sigma_bearing_deg: float
    formulation: Literal["centre", "origin"]
    measure: Literal["det", "area"]
    samples: int = Field(ge=2)
    fractions: int = Field(ge=2)
    lateral_range_m: list[float]
    fraction_range: list[float]


class CorrectingPowerReport(StrictModel):
    """The JSON written by ``lfcs paper correcting-power``."""

    setup: CorrectingPowerSetup
    table2: RecomputedTable
    table3: RecomputedTable
