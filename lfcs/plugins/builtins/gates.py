"""Built-in plugin ``lfcs-gates``: ``chi2``."""

from __future__ import annotations

from lfcs.plugins.hookspecs import hookimpl


@hookimpl
def lfcs_register_gates(registry):
    from lfcs.gating import Chi2Gate, Chi2GateParams

    registry.register("chi2", Chi2Gate, params=Chi2GateParams,
                      description="Chi-square gate on the squared Mahalanobis distance of an "
                                  "innovation.")
