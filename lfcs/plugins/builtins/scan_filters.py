"""Built-in plugin ``lfcs-scan-filters``: ``range-gate``, ``outlier`` and ``deskew``."""

from __future__ import annotations

from lfcs.plugins.hookspecs import hookimpl


@hookimpl
def lfcs_register_scan_filters(registry):
    from lfcs.scans.filters import (Deskew, DeskewParams, OutlierFilter, OutlierParams, RangeGate,
                                    RangeGateParams)

    registry.register("range-gate", RangeGate, params=RangeGateParams,
                      description="reject beams outside [min_range, max_range]")
    registry.register("outlier", OutlierFilter, params=OutlierParams,
                      description="reject isolated points (neighbour distance or median)")
    registry.register("deskew", Deskew, params=DeskewParams,
                      description="ego-motion compensation with (v, omega) over the sweep")
