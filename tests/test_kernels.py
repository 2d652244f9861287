"""The compiled kernels package: its one angle wrap, and numba kept out of ``import lfcs``.

Each kernel is checked against its numpy reference in the test module of its
public module (test_ekf, test_matching, test_motion, test_extract).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.geometry import wrap_angle
from lfcs.kernels.angles import wrap_angle as compiled_wrap

LFCS = Path(__file__).resolve().parents[1] / "lfcs"


def _compiled(values):
    return np.array([compiled_wrap(float(v)) for v in values])


def test_compiled_wrap_known_answers():
    assert compiled_wrap(0.0) == 0.0
    assert compiled_wrap(np.pi) == -np.pi            # [-pi, pi): +pi maps to -pi
    assert compiled_wrap(-np.pi) == -np.pi
    assert compiled_wrap(3 * np.pi / 2) == pytest.approx(-np.pi / 2, abs=1e-15)
    assert compiled_wrap(-7 * np.pi / 2) == pytest.approx(np.pi / 2, abs=1e-15)
    assert compiled_wrap(1000 * 2 * np.pi + 0.25) == pytest.approx(0.25, abs=1e-12)


def test_compiled_wrap_equals_geometry_on_many_values():
    multiples = np.arange(-10_000, 10_001) * np.pi    # +-pi and large multiples of it
    values = np.concatenate([
        np.linspace(-1000.0, 1000.0, 20_001),
        multiples,
        np.nextafter(multiples, np.inf),
        np.nextafter(multiples, -np.inf),
        [0.0, -0.0, 1e-300, -1e-300, 1e10, -1e10, 2.0 ** 52, -(2.0 ** 52)],
    ])
    expected = wrap_angle(values)
    got = _compiled(values)
    np.testing.assert_array_equal(got, expected)      # bit for bit: same arithmetic
    assert np.all(got >= -np.pi) and np.all(got < np.pi)  # half-open, also just below -pi


@settings(max_examples=300, deadline=None)
@given(st.floats(-1e12, 1e12, allow_nan=False))
def test_compiled_wrap_equals_geometry_property(angle):
    assert compiled_wrap(angle) == wrap_angle(angle)


def test_compiled_wrap_propagates_nan():
    assert np.isnan(compiled_wrap(float("nan")))
    assert np.isnan(compiled_wrap(float("inf")))


def test_numba_is_imported_only_inside_lfcs_kernels():
    offenders = [str(p.relative_to(LFCS)) for p in LFCS.rglob("*.py")
                 if "kernels" not in p.relative_to(LFCS).parts
                 and ("import numba" in p.read_text() or "from numba" in p.read_text())]
    assert offenders == []


@pytest.mark.parametrize("code", [
    "from lfcs.plugins.manager import load_registries; load_registries()",
    "import lfcs.localization.ekf, lfcs.localization.matching.nearest, lfcs.localization.motion.diffdrive, lfcs.scans.extract, lfcs.localization.pipeline",
])
def test_importing_lfcs_does_not_import_numba(code):
    check = f"{code}\nimport sys\nassert 'numba' not in sys.modules, 'numba imported'"
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", check],
                          capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "numba" not in proc.stderr


@pytest.mark.parametrize("args", [["--help"], ["plugins"]])
def test_cli_without_kernels_does_not_import_numba(args):
    proc = subprocess.run([sys.executable, "-X", "importtime", "-m", "lfcs.cli.main", *args],
                          capture_output=True, text=True, timeout=1800, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip()
    assert "numba" not in proc.stderr



@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"),
                    reason="nothing compiles as pure Python, so nothing is announced")
def test_a_cold_cache_is_announced_once_and_a_warm_stamp_dropped_by_a_source_change(
        tmp_path, monkeypatch):
    import lfcs.kernels as kernels
    from lfcs.testing.contract import run_inprocess

    src, cache = tmp_path / "src", tmp_path / "cache"
    src.mkdir()
    (src / "k.py").write_text("x = 1\n")
    monkeypatch.setattr(kernels, "_CACHE", cache)
    kernels.invalidate_stale_cache(src, cache)
    assert kernels.is_cold() and not kernels.is_warm()
    res = run_inprocess("extract", "--help")
    assert res.code == 0 and "lfcs: compiling kernels (once, about" in res.err
    assert "compiling" not in run_inprocess("validate", "--help").err  # no kernels there
    (cache / "k.f-1.py311.nbi").write_bytes(b"")
    kernels.mark_warm()
    assert not kernels.is_cold() and kernels.is_warm()
    assert "compiling" not in run_inprocess("extract", "--help").err
    (src / "k.py").write_text("x = 2\n")
    assert kernels.invalidate_stale_cache(src, cache)
    assert kernels.is_cold() and not kernels.is_warm()
