"""The ``lfcs evaluate`` report (JSON), as a pydantic model with a published schema."""

from __future__ import annotations

from typing import Literal, Optional

from pydantic import BaseModel, ConfigDict, Field, model_validator

from lfcs.io.results.reports import CommandLine, LfcsVersion

__all__ = ["RelationScores", "AbsoluteScores", "RelativeScores", "ErrorSeries", "ErrorOverTime",
           "UntrackedSpan", "EvaluationReport"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class RelationScores(_Strict):
    """The Freiburg relation metric (Kümmerle et al. 2009)."""

    used: int = Field(ge=0, description="relations scored: both stamps on scored rows of the "
                                        "trajectory")
    missing: int = Field(ge=0, description="relations with a stamp not in the trajectory")
    untracked: int = Field(0, ge=0, description="relations with both stamps in the trajectory "
                           "but an end on a row not tracked (unconfirmed or lost), not scored; "
                           "0 when every row is scored (version 3)")
    outside: int = Field(0, ge=0, description="relations left out by --start/--end, not counted "
                         "in used, missing or untracked (version 3)")
    trans_mean: Optional[float] = Field(None, description="mean translational error, metres")
    trans_std: Optional[float] = Field(None, description="its standard deviation, metres")
    trans_max: Optional[float] = Field(None, description="largest, metres")
    rot_mean_deg: Optional[float] = Field(None, description="mean rotational error, degrees")
    rot_std_deg: Optional[float] = Field(None, description="its standard deviation, degrees")
    rot_max_deg: Optional[float] = Field(None, description="largest, degrees")


class AbsoluteScores(_Strict):
    """Absolute trajectory error after rigid alignment to the truth."""

    matched: int = Field(ge=0, description="poses paired with the truth by time")
    trans_rmse: float = Field(description="metres")
    trans_mean: float = Field(description="metres")
    trans_max: float = Field(description="metres")
    rot_rmse_deg: float = Field(description="degrees")
    alignment: tuple[float, float, float] = Field(description="x, y (m), theta (rad) applied "
                                                             "to the estimate")


class RelativeScores(_Strict):
    """Relative pose error between consecutive paired poses."""

    pairs: int = Field(ge=0)
    trans_rmse: float = Field(description="metres")
    rot_rmse_deg: float = Field(description="degrees")


class ErrorSeries(_Strict):
    """One error over time: ``t`` (seconds, the trajectory's stamps) and ``error`` (metres)."""

    t: list[float]
    error: list[float] = Field(description="translational error, metres")

    @model_validator(mode="after")
    def _same_length(self):
        if len(self.t) != len(self.error):
            raise ValueError(f"t has {len(self.t)} values but error {len(self.error)}")
        return self


class ErrorOverTime(_Strict):
    """The errors behind ``lfcs evaluate --png``."""

    relations: Optional[ErrorSeries] = Field(None, description="each used relation, at t1")
    absolute: Optional[ErrorSeries] = Field(None, description="each scored paired pose, "
                                            "aligned")


class UntrackedSpan(_Strict):
    """A run of consecutive trajectory rows that were not tracked."""

    status: Literal["unconfirmed", "lost"] = Field(description="unconfirmed: before lfcs run "
                                                   "--global confirmed a pose; lost: the "
                                                   "monitor lost the track")
    t_start: float = Field(description="stamp of its first row, seconds")
    t_end: float = Field(description="stamp of its last row, seconds")
    rows: int = Field(ge=1)


class EvaluationReport(_Strict):
    """What ``lfcs evaluate --json`` writes.

    Version 2 added ``command``, ``lfcs_version`` and ``series``.  Version 3 scores the
    tracked rows by default (``rows``): it adds the row counts by status (``tracked``,
    ``unconfirmed``; ``lost`` counts the lost rows only), ``untracked_spans``, the
    relations not scored because an end was not tracked (``relations.untracked``), the
    figure of every row (``relations_all_rows``: version 2's ``relations``) and the
    ``start``/``end`` window.  Version 2 documents still read (their new fields empty).
    """

    format: Literal["lfcs-evaluation"] = "lfcs-evaluation"
    version: Literal[2, 3] = 3
    command: CommandLine
    lfcs_version: LfcsVersion = None
    trajectory: str = Field(description="the evaluated trajectory CSV")
    rows: Optional[Literal["tracked", "all"]] = Field(None, description="rows scored: the "
                                                      "tracked ones or every row (version 2: "
                                                      "every row)")
    start: Optional[float] = Field(None, description="relations and truth poses scored from "
                                   "this time on, seconds (--start)")
    end: Optional[float] = Field(None, description="... up to this time, seconds (--end)")
    scans: int = Field(ge=0, description="rows of the trajectory")
    tracked: Optional[int] = Field(None, ge=0, description="rows with status tracking")
    unconfirmed: Optional[int] = Field(None, ge=0, description="rows before lfcs run --global "
                                       "confirmed a pose")
    lost: int = Field(ge=0, description="rows with status lost (version 2: every row flagged "
                                        "lost, unconfirmed ones included)")
    lost_fraction: float = Field(ge=0, le=1, description="lost / scans")
    untracked_fraction: Optional[float] = Field(None, ge=0, le=1, description="rows not "
                                                "tracked (unconfirmed or lost) / scans")
    untracked_spans: Optional[list[UntrackedSpan]] = Field(None, description="the runs of rows "
                                                           "not tracked, in time order")
    relations: Optional[RelationScores] = Field(None, description="relation metric of the "
                                                "scored rows (see rows)")
    relations_all_rows: Optional[RelationScores] = Field(None, description="relation metric of "
                                                         "every row, lost and unconfirmed ones "
                                                         "too (version 2's figure)")
    absolute: Optional[AbsoluteScores] = None
    relative: Optional[RelativeScores] = None
    series: Optional[ErrorOverTime] = Field(None, description="the errors over time")
