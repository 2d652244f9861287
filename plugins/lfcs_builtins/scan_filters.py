"""Built-in plugin: scan filters ``range-gate``, ``outlier`` and ``deskew``.

Each component has ``apply(scan, motion=None) -> LaserScan`` and sets the
beams it rejects to NaN (:mod:`lfcs.filters` holds the numerics).
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from lfcs.hookspecs import hookimpl

__all__ = ["RangeGateParams", "OutlierParams", "DeskewParams", "RangeGate",
           "OutlierFilter", "Deskew"]


class RangeGateParams(BaseModel):
    """Parameters of ``range-gate``."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    min_range: float = Field(0.0, ge=0, description="shortest kept range, metres")
    max_range: float | None = Field(None, gt=0, description="longest kept range, metres "
                                    "(default: the scan's range_max)")

    @model_validator(mode="after")
    def _ordered(self):
        if self.max_range is not None and self.max_range <= self.min_range:
            raise ValueError("max_range must be greater than min_range")
        return self


class OutlierParams(BaseModel):
    """Parameters of ``outlier`` (isolated-point removal)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    method: Literal["neighbour", "median"] = Field(
        "neighbour", description="neighbour: too few close adjacent points; "
        "median: too far from the window's median range")
    half_width: int = Field(1, ge=1, le=50, description="beams on each side considered")
    max_distance: float = Field(0.1, gt=0, description="neighbour: allowed point distance, "
                                "metres, on top of spacing_factor beam spacings")
    spacing_factor: float = Field(3.0, ge=0, description="neighbour: beam spacings allowed")
    min_neighbours: int = Field(1, ge=1, description="neighbour: close neighbours required")
    max_deviation: float = Field(0.3, gt=0, description="median: allowed |r - median|, metres")
    relative: float = Field(0.05, ge=0, description="median: plus this fraction of the median")


class DeskewParams(BaseModel):
    """Parameters of ``deskew`` (ego-motion compensation)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    reference: Literal["first", "middle", "last"] = Field(
        "first", description="beam whose pose the de-skewed scan is expressed in")
    max_gap: float = Field(0.3, ge=0, description="depth jump not interpolated, metres ...")
    gap_ratio: float = Field(0.25, ge=0, description="... plus this fraction of the range")


class RangeGate:
    """Rejects beams outside ``[min_range, max_range]`` (and invalid ones)."""

    def __init__(self, params: RangeGateParams):
        self.params = params

    def apply(self, scan, motion=None):
        from lfcs.filters import range_gate

        hi = math.inf if self.params.max_range is None else self.params.max_range
        return range_gate(scan, self.params.min_range, hi)


class OutlierFilter:
    """Rejects isolated points (neighbour distance or median test)."""

    def __init__(self, params: OutlierParams):
        self.params = params

    def apply(self, scan, motion=None):
        from lfcs.filters import isolated_outliers, median_outliers

        p = self.params
        if p.method == "median":
            return median_outliers(scan, p.half_width, p.max_deviation, p.relative)
        return isolated_outliers(scan, p.max_distance, p.spacing_factor, p.half_width,
                                 p.min_neighbours)


class Deskew:
    """De-skews a scan with the sensor's ``(v, omega)`` during the sweep.

    Without ``motion`` or without ``time_increment`` only invalid beams are
    set to NaN.
    """

    def __init__(self, params: DeskewParams):
        self.params = params

    def apply(self, scan, motion=None):
        from lfcs.filters import deskew

        v, omega = (0.0, 0.0) if motion is None else (float(m) for m in motion)
        return deskew(scan, v, omega, reference=self.params.reference,
                      max_gap=self.params.max_gap, gap_ratio=self.params.gap_ratio)


@hookimpl
def lfcs_register_scan_filters(registry):
    registry.register("range-gate", RangeGate, params=RangeGateParams,
                      description="reject beams outside [min_range, max_range]")
    registry.register("outlier", OutlierFilter, params=OutlierParams,
                      description="reject isolated points (neighbour distance or median)")
    registry.register("deskew", Deskew, params=DeskewParams,
                      description="ego-motion compensation with (v, omega) over the sweep")
