"""File boundary: readers, writers, file-format models, figures and schemas, by kind of file.

The only modules (with :mod:`lfcs.cli`) that touch files:

* :mod:`.files` -- generic primitives: atomic outputs, output guards, text and
  JSON/TOML files (what every reader and writer below uses);
* :mod:`.plans` -- floor plans and building models: DXF, segments JSON, area
  polygons, IFC;
* :mod:`.logs` -- laser logs: CARMEN, JSON lines, ROS 1/2 bags, scan text;
* :mod:`.trajectories` -- trajectories, ground truth, relations;
* :mod:`.maps` -- the native line map JSON and the ROS map_server grid;
* :mod:`.results` -- what the commands report: evaluation, sign-off, audit,
  extracted lines, their shared provenance fields;
* :mod:`.recording` -- MCAP recordings for Foxglove;
* :mod:`.figures` -- every picture; :mod:`.schemas` -- the JSON Schemas of every
  file format (pydantic models with ``extra="forbid"``).

The HTML deployment report is a feature of its own, whole in :mod:`lfcs.report`.

May import: the core (:mod:`lfcs.mapping`, :mod:`lfcs.scans`,
:mod:`lfcs.localization`, :mod:`lfcs.audit`, :mod:`lfcs.paper`) and the
shared primitives.  Never :mod:`lfcs.cli`, the plugin layer (:mod:`lfcs.plugins`) or pluggy.
"""
