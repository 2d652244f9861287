"""IFC building models (ISO 16739) read with the optional ``ifcopenshell`` (``lfcs[ifc]``).

:mod:`lfcs.io.plans.ifc.model` opens a model and lists its storeys and elements;
:mod:`lfcs.io.plans.ifc.meshing` meshes elements with the geometry kernel (and
finds their glass); :mod:`lfcs.io.plans.ifc.reader` cuts a storey at scanning
heights into a :class:`~lfcs.mapping.plan.Plan` with exact per-face height
intervals; :mod:`lfcs.io.plans.ifc.check` gives a storey's wall figures on the
reference sections' definition and on the map's.
"""

__all__: list[str] = []
