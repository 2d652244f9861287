"""The kernel tests once more as plain Python (``NUMBA_DISABLE_JIT=1``), and the cache rule."""

import os
import subprocess
import sys

import pytest
from conftest import ROOT

from lfcs.kernels import invalidate_stale_cache

#: Test files that exercise every compiled kernel against its numpy reference.
KERNEL_TESTS = ["tests/test_kernels.py", "tests/test_extract.py", "tests/test_matching.py",
                "tests/test_ekf.py", "tests/test_motion.py"]


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="already pure Python")
def test_kernel_tests_pass_as_bounds_checked_python():
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           "-p", "no:xdist", *KERNEL_TESTS], cwd=ROOT, capture_output=True,
                          text=True, env={**os.environ, "NUMBA_DISABLE_JIT": "1"}, timeout=3600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]


def test_a_source_edit_invalidates_the_cached_kernels(tmp_path):
    src, cache = tmp_path / "kernels", tmp_path / "kernels" / "__pycache__"
    src.mkdir()
    (src / "angles.py").write_text("def wrap(a):\n    return a\n")
    cache.mkdir()
    (cache / "other.f-1.py311.nbi").write_text("index")
    assert invalidate_stale_cache(src, cache)          # no digest yet: cannot trust it
    (cache / "other.f-1.py311.nbi").write_text("index")
    (cache / "other.f-1.py311.1.nbc").write_text("code")
    assert not invalidate_stale_cache(src, cache)      # unchanged sources: kept
    assert (cache / "other.f-1.py311.nbi").exists()
    (src / "angles.py").write_text("def wrap(a):\n    return -a\n")
    assert invalidate_stale_cache(src, cache)          # an edit of another file: all gone
    assert not list(cache.glob("*.nb?"))
    assert not invalidate_stale_cache(src, cache)
