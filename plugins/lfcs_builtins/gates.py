"""Built-in plugin: gates (registered through the lfcs hooks)."""

from __future__ import annotations

from lfcs.hookspecs import hookimpl


def make_chi2_gate(params):
    """Chi-square gate on the squared Mahalanobis distance of an innovation."""
    from lfcs.gating import Chi2Gate

    return Chi2Gate(params)


@hookimpl
def lfcs_register_gates(registry):
    from lfcs.gating import Chi2GateParams

    registry.register("chi2", make_chi2_gate, params=Chi2GateParams)
