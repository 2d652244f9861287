"""Test-side name of :mod:`lfcs.testing.contract` (the in-process CLI contract helpers)."""

from lfcs.testing.contract import (Outcome, check_contract, contract_violations, room_log,
                                   room_map, run_inprocess, snapshot)
