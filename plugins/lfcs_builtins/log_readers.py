"""Built-in plugin: log readers (registered through the lfcs hooks)."""

from __future__ import annotations

import math
from typing import Optional

from pydantic import BaseModel, ConfigDict, Field

from lfcs.hookspecs import hookimpl


def _scans_text(params):
    """One scan a line: stamp angle_min angle_increment range_min range_max n r..."""
    from lfcs.io.scantext import ScanTextReader

    return ScanTextReader()


class CarmenParams(BaseModel):
    """Parameters of the ``carmen`` log reader."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    fov_deg: Optional[float] = Field(
        None, gt=0, le=360,
        description="FLASER field of view, degrees (n beams span [-fov/2, +fov/2]); default 180")


def _carmen(params):
    """CARMEN logs (FLASER, ROBOTLASER1, ODOM), plain or gzipped, streamed."""
    from lfcs.io.carmen import CarmenReader

    return CarmenReader(None if params.fov_deg is None else math.radians(params.fov_deg))


@hookimpl
def lfcs_register_log_readers(registry):
    registry.register("carmen", _carmen, params=CarmenParams,
                      suffixes=(".clf", ".clf.gz", ".log", ".log.gz"))
    from lfcs.io.scantext import SUFFIXES

    registry.register("scans-text", _scans_text, suffixes=SUFFIXES)
