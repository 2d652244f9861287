"""The JSON Schemas lfcs publishes, generated from its pydantic models.

``lfcs schema`` writes them to ``schemas/``; a test fails when the committed
files are stale.  Add a model here to publish its schema.
"""

from __future__ import annotations

import importlib
import json

__all__ = ["SCHEMAS", "schema_documents"]

#: file name -> "module:Model" of each published schema.
SCHEMAS = {
    "lfcs-map.v1.schema.json": "lfcs.io.maps.mapjson:MapFileModel",
    "lfcs-audit-report.v3.schema.json": "lfcs.io.results.audit_outputs:AuditReportModel",
    "lfcs-lines.v1.schema.json": "lfcs.io.results.lines_json:LinesFileModel",
    "lfcs-log-record.v1.schema.json": "lfcs.io.logs.jsonl_log:LogRecordModel",
    "lfcs-segments.v1.schema.json": "lfcs.io.plans.segments_json:SegmentsFileModel",
    "lfcs-layers.v1.schema.json": "lfcs.mapping.layers:LayerConfig",
    "lfcs-pipeline.v1.schema.json": "lfcs.localization.config:PipelineConfig",
    "lfcs-unevenness.v1.schema.json": "lfcs.io.results.reports:UnevennessReport",
    "lfcs-correcting-power.v1.schema.json": "lfcs.io.results.reports:CorrectingPowerReport",
    "lfcs-evaluation.v3.schema.json": "lfcs.io.results.evaluation_json:EvaluationReport",
    "lfcs-signoff.v2.schema.json": "lfcs.io.results.signoff_json:SignoffReport",
    "lfcs-plan-layers.v1.schema.json": "lfcs.io.results.layers_json:LayersReport",
}


def _load(ref: str):
    module, _, name = ref.partition(":")
    return getattr(importlib.import_module(module), name)


def schema_documents() -> dict[str, str]:
    """File name -> schema JSON text (deterministic, trailing newline)."""
    out = {}
    for filename, ref in SCHEMAS.items():
        model = _load(ref)
        doc = model.model_json_schema(by_alias=True)
        doc = {"$schema": "https://json-schema.org/draft/2020-12/schema",
               "$id": f"urn:lfcs:schema:{filename.removesuffix('.schema.json')}", **doc}
        out[filename] = json.dumps(doc, indent=2, sort_keys=False) + "\n"
    return out
