"""Scans -> lines: the laser side of the paper (§4.2, §5, §6).

:mod:`.scan` (:class:`~lfcs.scans.scan.LaserScan`, log events and the
time-order policy) -> :mod:`.filters` (range gate, outliers, de-skew) ->
:mod:`.linefit` (ML line fit with the Eqs. 11-18 covariance) ->
:mod:`.extract` (split-and-merge) ; :mod:`.unevenness` (the index U = P/C
and the roughness indicators of a scan, their statistics over time).

May import: the shared primitives (geometry, noise, gating, errors,
features) and :mod:`lfcs.kernels`.  Never :mod:`lfcs.io`, :mod:`lfcs.cli`,
the plugin layer (:mod:`lfcs.plugins`) or pluggy.
"""
