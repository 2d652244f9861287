"""Built-in plugin: plan readers (registered through the lfcs hooks)."""

from __future__ import annotations

from lfcs.hookspecs import hookimpl
from lfcs.registry import NoParams


def _make_dxf_reader(params):
    """DXF floor plans (ezdxf): lines, polylines, arcs, circles, ellipses, splines, blocks."""
    from lfcs.io.dxf_reader import DxfPlanReader

    return DxfPlanReader(params)


@hookimpl
def lfcs_register_plan_readers(registry):
    registry.register("dxf", _make_dxf_reader, params=NoParams, suffixes=(".dxf",))
