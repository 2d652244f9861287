"""The ``lfcs evaluate`` report (JSON), as a pydantic model with a published schema."""

from __future__ import annotations

from typing import Literal, Optional

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["RelationScores", "AbsoluteScores", "RelativeScores", "EvaluationReport"]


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


class EvaluationReport(_Strict):
    """What ``lfcs evaluate --json`` writes."""

    format: Literal["lfcs-evaluation"] = "lfcs-evaluation"
    version: Literal[1] = 1
    trajectory: str = Field(description="the evaluated trajectory CSV")
    scans: int = Field(ge=0, description="rows of the trajectory")
    lost: int = Field(ge=0, description="rows flagged lost")
    lost_fraction: float = Field(ge=0, le=1)
    relations: Optional[RelationScores] = None
    absolute: Optional[AbsoluteScores] = None
    relative: Optional[RelativeScores] = None
