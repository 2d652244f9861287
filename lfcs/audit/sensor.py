"""The range sensor an audit assumes: height, range, field of view, beams, noise.

Beams lie on one circular grid of ``n = round(360 / resolution)`` bearings
``phi_k = -pi + k * 2 pi / n`` (radians, map-aligned frame at the cell); the
headings tested are multiples of that step, so every heading's beams are a
window of the same grid.  A 360 degree sensor needs one heading; a 180 or
270 degree one is tested at ``headings`` equally spaced headings.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import ConfigDict, Field, model_validator

from lfcs.models import StrictModel
from lfcs.noise import PolarNoise

__all__ = ["SensorModel", "DEFAULT_HEADINGS"]

#: Headings tested by default for a sensor narrower than 360 degrees.
DEFAULT_HEADINGS = 8


class SensorModel(StrictModel):
    """A 2D laser range-finder mounted on the robot.

    Attributes
    ----------
    height : float
        Scanning-plane height above the floor, metres.
    max_range : float
        Maximum range, metres.
    fov_deg : float
        Field of view, degrees, in ``(0, 360]``.
    resolution_deg : float
        Angular step between beams, degrees.
    noise : PolarNoise
        Per-beam range and bearing noise (Eq. 12).
    headings : int or None
        Headings tested (``None``: 1 for 360 degrees, else
        :data:`DEFAULT_HEADINGS`).
    """

    model_config = ConfigDict(frozen=True)

    height: float = Field(2.0, description="scanning-plane height, metres")
    max_range: float = Field(10.0, gt=0, allow_inf_nan=False, description="metres")
    fov_deg: float = Field(360.0, gt=0, le=360, description="field of view, degrees")
    resolution_deg: float = Field(0.5, gt=0, le=10, description="beam step, degrees")
    noise: PolarNoise = Field(default_factory=PolarNoise)
    headings: int | None = Field(None, ge=1, le=360, description="headings tested")

    @model_validator(mode="after")
    def _check(self):
        if not math.isfinite(self.height):
            raise ValueError("height must be finite")
        if self.full_circle and self.headings not in (None, 1):
            raise ValueError("a 360 degree sensor is tested at one heading")
        return self

    # ---------------------------------------------------------------- derived
    @property
    def full_circle(self) -> bool:
        """True when the field of view is the whole circle."""
        return self.fov_deg >= 360.0

    @property
    def beams_per_turn(self) -> int:
        """``n``: bearings on the full circle grid."""
        return max(8, int(round(360.0 / self.resolution_deg)))

    @property
    def step(self) -> float:
        """Beam step actually used, radians (``2 pi / n``)."""
        return 2.0 * math.pi / self.beams_per_turn

    @property
    def n_headings(self) -> int:
        """Number of headings tested."""
        if self.full_circle:
            return 1
        return self.headings or DEFAULT_HEADINGS

    def heading_indices(self) -> np.ndarray:
        """Grid index of each heading (bearing ``-pi + k step``), shape (H,)."""
        n = self.beams_per_turn
        j = np.arange(self.n_headings)
        return (np.round(j * n / self.n_headings).astype(np.int64) + n // 2) % n

    def headings_rad(self) -> np.ndarray:
        """Headings tested, radians in ``[-pi, pi)``, shape (H,)."""
        return -math.pi + self.heading_indices() * self.step

    def half_window(self) -> int:
        """Beams on each side of the heading within the field of view."""
        return int(round(math.radians(self.fov_deg) / 2.0 / self.step))

    def windows(self) -> np.ndarray:
        """Grid index windows ``[w0, w1)`` of each heading, shape (H, 2).

        ``w0`` is in ``[0, n)``; ``w1 - w0`` is the number of beams of a scan
        (``n`` for a full circle).
        """
        n = self.beams_per_turn
        if self.full_circle:
            return np.array([[0, n]], dtype=np.int64)
        half = self.half_window()
        w0 = (self.heading_indices() - half) % n
        return np.stack([w0, w0 + 2 * half + 1], axis=1)
