"""Compile every numba kernel once, before a test session (or a benchmark) needs it.

The first use of each kernel compiles it (``cache=True`` keeps it afterwards, in
``lfcs/kernels/__pycache__``).  On a fresh checkout a parallel test run would
compile the same kernels in every worker and every CLI subprocess at once; on a
loaded machine that takes minutes and trips the tests' hang guards.
:func:`warm_kernels` runs, once, the commands that use every kernel on the
bundled office sample (convert; run with an MCAP recording: extraction,
matching, EKF, motion, the recording's framing; simulate: ray casting, the
crowd, the scanner) and stamps the cache as warm (:func:`lfcs.kernels.is_warm`).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from lfcs import kernels

__all__ = ["warm_kernels"]

ROOT = Path(__file__).resolve().parents[2]
MAPS = ROOT / "maps"


def _commands(work: Path) -> list[list[str]]:
    m = str(work / "map.json")
    return [
        ["convert", str(MAPS / "office.dxf"), "--layer-config", str(MAPS / "office-layers.toml"),
         "-o", m],
        ["run", "--map", m, "--log", str(MAPS / "office-walk.jsonl.gz"), "--height", "2.0",
         "--config", str(MAPS / "pipeline.toml"), "--out", str(work / "walk.csv"),
         "--mcap", str(work / "walk.mcap")],
        ["simulate", m, "--height", "0.3", "-o", str(work / "sim.jsonl"), "--truth",
         str(work / "sim-truth.csv"), "--people", "5", "--seconds", "3", "--seed", "1"],
    ]


def warm_kernels(timeout: float = 3600.0) -> float | None:
    """Compile every kernel into the cache unless it is warm; the seconds it took, or
    ``None`` when there was nothing to do.  Raises ``RuntimeError`` if a command fails.
    """
    if kernels.is_warm() or not (MAPS / "office-walk.jsonl.gz").is_file():
        return None
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="lfcs-warmup-") as tmp:
        for args in _commands(Path(tmp)):
            proc = subprocess.run([sys.executable, "-m", "lfcs.cli.main", *args],
                                  capture_output=True, text=True, timeout=timeout,
                                  stdin=subprocess.DEVNULL)
            if proc.returncode != 0:
                raise RuntimeError(f"kernel warm-up: lfcs {args[0]} failed: {proc.stderr[-500:]}")
    kernels.mark_warm()
    return time.monotonic() - t0
