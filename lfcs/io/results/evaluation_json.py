"""The ``lfcs evaluate`` report (JSON), as a pydantic model with a published schema."""

from __future__ import annotations

from typing import Literal, Optional

from pydantic import BaseModel, ConfigDict, Field, model_validator

from lfcs.io.results.reports import CommandLine, LfcsVersion

__all__ = ["RelationScores", "AbsoluteScores", "RelativeScores", "ErrorSeries", "ErrorOverTime",
           "EvaluationReport"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class RelationScores(_Strict):
    """The Freiburg relation metric (Kümmerle et al. 2009)."""

    used: int = Field(ge=0, description="relations whose two stamps are in the trajectory")
    missing: int = Field(ge=0, description="relations with a stamp not in the trajectory")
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
    absolute: Optional[ErrorSeries] = Field(None, description="each paired pose, aligned")


class EvaluationReport(_Strict):
    """What ``lfcs evaluate --json`` writes.

    Version 2 added ``command``, ``lfcs_version`` and ``series``.
    """

    format: Literal["lfcs-evaluation"] = "lfcs-evaluation"
    version: Literal[2] = 2
    command: CommandLine
    lfcs_version: LfcsVersion = None
    trajectory: str = Field(description="the evaluated trajectory CSV")
    scans: int = Field(ge=0, description="rows of the trajectory")
    lost: int = Field(ge=0, description="rows flagged lost")
    lost_fraction: float = Field(ge=0, le=1)
    relations: Optional[RelationScores] = None
    absolute: Optional[AbsoluteScores] = None
    relative: Optional[RelativeScores] = None
    series: Optional[ErrorOverTime] = Field(None, description="the errors over time")
