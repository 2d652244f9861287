"""Shared fixtures: the real-data folder and running the CLI as a user does."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("LFCS_SHARED_DATA", ROOT.parent / "shared" / "data"))


def shared_file(relative: str) -> Path:
    """A file of ../shared/data, or skip the test with the reason."""
    path = SHARED_DATA / relative
    if not path.exists():
        pytest.skip(f"real data {relative} not available (../shared/data absent)")
    return path


@pytest.fixture
def shared():
    """``shared("dxf/ceco-house.dxf")`` -> Path, skipping when absent."""
    return shared_file


class CliResult:
    def __init__(self, proc: subprocess.CompletedProcess):
        self.code = proc.returncode
        self.out = proc.stdout
        self.err = proc.stderr

    def __repr__(self):
        return f"CliResult(code={self.code}, out={self.out[-500:]!r}, err={self.err[-500:]!r})"


#: hang guard of a CLI subprocess, seconds: a command of the suite takes well under a minute
#: on a quiet machine once the kernels are compiled (:func:`pytest_configure`)
CLI_HANG_GUARD_S = 1800


def _private_bytecode_cache() -> None:
    """Let the suite's subprocesses reuse compiled bytecode where the user turned it off.

    With ``PYTHONDONTWRITEBYTECODE`` set, every CLI subprocess of the suite (hundreds)
    compiles lfcs and its dependencies from source again: 0.8 s instead of 0.5 s per
    ``lfcs --version``.  The bytecode then goes to a private temporary folder
    (``PYTHONPYCACHEPREFIX``), removed at exit: nothing is written beside the sources
    or in site-packages, as the setting asked; what the tests run is the same code.
    """
    if not os.environ.get("PYTHONDONTWRITEBYTECODE") or os.environ.get("PYTHONPYCACHEPREFIX"):
        return
    import atexit
    import shutil
    import tempfile

    prefix = tempfile.mkdtemp(prefix="lfcs-tests-pyc-")
    atexit.register(shutil.rmtree, prefix, ignore_errors=True)
    os.environ["PYTHONPYCACHEPREFIX"] = prefix
    del os.environ["PYTHONDONTWRITEBYTECODE"]


_private_bytecode_cache()


def pytest_configure(config):
    """Compile every numba kernel once, before any test (or xdist worker) needs it.

    On a fresh checkout the workers and every CLI subprocess would otherwise compile
    the same kernels at once; on a loaded machine that takes minutes.
    """
    if hasattr(config, "workerinput") or os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        return
    from lfcs.testing.warmup import warm_kernels

    seconds = warm_kernels()
    if seconds is not None:
        sys.stderr.write(f"lfcs tests: compiled the numba kernels once ({seconds:.0f} s)\n")


def pytest_sessionfinish(session, exitstatus):
    """Name the kernels compiled after the warm-up (a new kernel or a new signature of one:
    a call path :mod:`lfcs.testing.warmup` misses, which a test paid for)."""
    if hasattr(session.config, "workerinput") or os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        return
    from lfcs.testing.warmup import compiled_after_warmup

    late = compiled_after_warmup()
    if late:
        names = ", ".join(sorted({name.split(".py")[0] for name in late}))
        sys.stderr.write(f"lfcs tests: {len(late)} kernel(s) compiled since the warm-up "
                         f"(add their call paths to lfcs/testing/warmup.py): {names}\n")


def run_cli(*args, cwd=None, timeout=CLI_HANG_GUARD_S, env=None) -> CliResult:
    """Run ``lfcs ARGS`` in a subprocess, as a user would (``timeout``: a hang guard only)."""
    proc = subprocess.run([sys.executable, "-m", "lfcs.cli.main", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=timeout,
                          env={**os.environ, "COLUMNS": "200", **(env or {})},
                          stdin=subprocess.DEVNULL)
    return CliResult(proc)


@pytest.fixture
def cli():
    """``cli("convert", plan, "-o", out)`` -> CliResult with code/out/err."""
    return run_cli


def assert_user_error(result: CliResult, *needles: str) -> None:
    """Exit 2, one line on stderr naming what is wrong, no traceback."""
    assert result.code == 2, result
    assert "Traceback" not in result.err, result
    lines = [l for l in result.err.splitlines() if l.strip()]
    assert len(lines) == 1, result
    for needle in needles:
        assert needle in lines[0], (needle, result)


@pytest.fixture(scope="module")
def dask_scheduler():
    """The address of a 2-worker ``dask.distributed.LocalCluster`` (worker threads, tcp, so
    a CLI subprocess reaches it) for ``--scheduler`` tests."""
    distributed = pytest.importorskip("distributed", reason="distributed is in lfcs's test extra")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  protocol="tcp://", dashboard_address=None) as cluster:
        yield cluster.scheduler_address
