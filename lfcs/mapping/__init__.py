"""Plan -> line map: the conversion chain of ``lfcs convert``.

One direction, each step importing only the ones before it:
:mod:`.plan` (the in-memory plan, metres) -> :mod:`.layers` (layer
selection and heights) -> :mod:`.cleanup` (snapping, noding, de-duplication;
its vertex table and category codes) -> :mod:`.regions` (closed regions and
their sides) -> :mod:`.orientation` (which side of a segment is free space)
-> :mod:`.map_covariance` (as-built covariances) -> :mod:`.convert`
(:class:`~lfcs.linemap.LineMap`).  Beside the chain: :mod:`.plausibility`
(does the declared unit give a plausible building?) and :mod:`.grid`
(occupancy rasters of a map).

May import: the shared primitives at the top of :mod:`lfcs` (geometry,
noise, errors, linemap), :mod:`lfcs.kernels`, and :mod:`lfcs.io` only where a
file is the input (a layer config).  Never :mod:`lfcs.cli`,
the plugin layer (:mod:`lfcs.plugins`) or pluggy.
"""
