"""Built-in plugin: the segments JSON plan reader ("segments-json")."""

from __future__ import annotations

from lfcs.hookspecs import hookimpl


def make_segments_reader(params):
    """Segments JSON plans ({"units", "segments": [{"start", "end", "faces", ...}]})."""
    from lfcs.io.segments_json import SegmentsJsonReader

    return SegmentsJsonReader(params)


@hookimpl
def lfcs_register_plan_readers(registry):
    registry.register("segments-json", make_segments_reader, suffixes=(".json",),
                      description="segments JSON plans (start/end/faces/layer/z/transparent)")
