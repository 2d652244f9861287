"""File boundary: readers, writers, file-format models, figures and schemas.

The only modules (with :mod:`lfcs.cli`) that touch files: plan readers
(DXF, segments JSON), log readers (CARMEN, JSON lines, scan text, ROS bags),
the native map, lines, trajectory and report formats (pydantic models with
``extra="forbid"``, published as JSON Schemas by :mod:`.schemas`), atomic
outputs (:mod:`.atomic`) and figures (:mod:`.figures`).

May import: the core (:mod:`lfcs.mapping`, :mod:`lfcs.scans`,
:mod:`lfcs.localization`, :mod:`lfcs.audit`, :mod:`lfcs.paper`) and the
shared primitives.  Never :mod:`lfcs.cli`, :mod:`lfcs.builtins` or pluggy.
"""
