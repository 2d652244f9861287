"""The paper's own analyses: correcting power (Theorem 1, Tables 2-3).

:mod:`.tables` holds the values printed in the paper; :mod:`.correcting_power`
recomputes them.

May import: the shared primitives.  Never :mod:`lfcs.io`, :mod:`lfcs.cli`,
the plugin layer (:mod:`lfcs.plugins`) or pluggy.
"""
