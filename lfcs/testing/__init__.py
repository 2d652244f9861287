"""Conformance kit: check that a component honours its contract.

A plugin author's tests call these on their component (see docs/plugins.md)::

    from lfcs.testing import check_line_extractor

    def test_my_extractor_conforms():
        check_line_extractor(MyExtractor(MyParams(seed=1)))

Each ``check_*`` function exercises a component of one kind of
:mod:`lfcs.components` on inputs the kit makes (or that you pass), and
raises :class:`AssertionError` with a message naming the component and the
broken rule: shapes, units (angles in ``[-pi, pi)``, ``rho >= 0``), finite
values, symmetric positive-definite covariances, inputs left unmodified
(compared with copies) and determinism (two calls give identical results, so
randomised components must seed their generator per call from a parameter).
Each returns a small summary (counts) for the test to report or check.
"""

from __future__ import annotations

from lfcs.testing._base import synthetic_context, synthetic_linemap, synthetic_scans
from lfcs.testing._estimation import check_gate, check_matcher, check_motion_model
from lfcs.testing._files import check_log_reader, check_plan_reader
from lfcs.testing._scans import check_line_extractor, check_scan_filter

__all__ = ["synthetic_scans", "synthetic_linemap", "synthetic_context", "check_line_extractor", "check_scan_filter",
           "check_log_reader", "check_matcher", "check_motion_model", "check_gate",
           "check_plan_reader"]
