"""lfcs.limits: documented caps, raised by environment variables, one-line messages."""

import math

import numpy as np
import pytest

from lfcs.errors import InputError
from lfcs.limits import LIMITS, LimitError, check_extent, check_limit, limit, limit_message


def test_defaults_and_environment_overrides(monkeypatch):
    for name, (var, default, _, _) in LIMITS.items():
        monkeypatch.delenv(var, raising=False)
        assert limit(name) == default
    monkeypatch.setenv("LFCS_MAX_AUDIT_CELLS", "5_000_000")
    assert limit("audit_cells") == 5_000_000
    for junk in ("0", "-3", "1e9", "lots", ""):  # ignored: a typo cannot lift a limit
        monkeypatch.setenv("LFCS_MAX_AUDIT_CELLS", junk)
        assert limit("audit_cells") == LIMITS["audit_cells"][1]


def test_message_names_the_limit_and_how_to_raise_it(monkeypatch):
    monkeypatch.delenv("LFCS_MAX_MINSERT", raising=False)
    assert limit_message("minsert", 10**10, "100000 x 100000") == (
        "copies of one MINSERT 10,000,000,000 exceeds the limit of 100,000 copies "
        "(100000 x 100000); raise it with LFCS_MAX_MINSERT=N if this is intended")
    with pytest.raises(LimitError) as info:
        check_limit("plan.dxf", "minsert", 100_001)
    assert str(info.value).startswith("plan.dxf: copies of one MINSERT 100,001 exceeds")
    assert info.value.limit_name == "minsert" and info.value.exit_code == 2
    check_limit("plan.dxf", "minsert", 100_000)  # at the limit: allowed


def test_check_extent(monkeypatch):
    monkeypatch.delenv("LFCS_MAX_MAP_EXTENT", raising=False)
    check_extent("m.json", np.zeros((0, 2)))
    check_extent("m.json", [[4.5e6, 5.3e6], [4.5e6 + 100, 5.3e6 + 80]])  # UTM-like: fine
    with pytest.raises(InputError, match="1e\\+08 m from the origin"):
        check_extent("m.json", [[0, 0], [1e8, 0]])
    with pytest.raises(InputError, match="non-finite"):
        check_extent("m.json", [[0, 0], [math.nan, 0]])
    with pytest.raises(LimitError, match="map extent 200,000 exceeds the limit of 100,000 m"):
        check_extent("m.json", [[0, 0], [2e5, 0]])
    monkeypatch.setenv("LFCS_MAX_MAP_EXTENT", "300000")
    check_extent("m.json", [[0, 0], [2e5, 0]])


def test_by_default_no_audit_is_let_past_2_gb(monkeypatch):
    # issue 24's policy: the memory estimate is capped at 2,000 MB.  With the report's
    # per-cell arrays written block by block (about 0.77 KB per cell at one heading) the
    # whole cell limit (2 M cells, ~1.6 GB) fits at one height and heading, so the cell limit
    # binds there; two heights (--compare-heights) or 8 headings of it are refused up front
    from lfcs.audit.area_coverage import audit_memory_mb

    monkeypatch.delenv("LFCS_MAX_AUDIT_MEMORY", raising=False)
    assert limit("audit_memory") == 2_000
    cells = LIMITS["audit_cells"][1]
    assert audit_memory_mb(cells, 1) < limit("audit_memory")
    assert audit_memory_mb(2 * cells, 1) > limit("audit_memory")
    assert audit_memory_mb(cells, 8) > limit("audit_memory")
