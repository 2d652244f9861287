"""Built-in plugin ``lfcs-plan-readers``: the ``dxf``, ``segments-json`` and ``ifc`` plan readers."""

from __future__ import annotations

from lfcs.plugins.hookspecs import hookimpl


@hookimpl
def lfcs_register_plan_readers(registry):
    from lfcs.io.plans.dxf_reader import DxfPlanReader
    from lfcs.io.plans.ifc.reader import IfcPlanReader
    from lfcs.io.plans.segments_json import SegmentsJsonReader
    from lfcs.plugins.registry import NoParams

    registry.register("dxf", DxfPlanReader, params=NoParams, suffixes=(".dxf",),
                      description="DXF floor plans (ezdxf): lines, polylines, arcs, circles, "
                                  "ellipses, splines, blocks")
    registry.register("segments-json", SegmentsJsonReader, suffixes=(".json",),
                      description="segments JSON plans (start/end/faces/layer/z/transparent)")
    registry.register("ifc", IfcPlanReader, params=NoParams, suffixes=(".ifc",),
                      description="IFC building models (ifcopenshell, extra lfcs[ifc]): a "
                                  "storey cut at scanning heights, glass transparent")
