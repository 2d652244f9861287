"""Compile every numba kernel once, before a test session (or a benchmark) needs it.

The first use of each kernel compiles it (``cache=True`` keeps it afterwards, in
``lfcs/kernels/__pycache__``).  On a fresh checkout a parallel test run would
compile the same kernels in every worker and every CLI subprocess at once; on a
loaded machine that takes minutes and trips the tests' hang guards.
:func:`warm_kernels` runs, once, the commands that use every kernel on the
bundled office sample (convert; run with an MCAP recording: extraction,
JCBB, EKF, the odometry model, the recording's framing; run again with the
nearest-neighbour matcher, the diff-drive model and a truth in the recording;
audit: the envelope; simulate with one laser and with two: ray casting, the
crowd, the scanner) and stamps the cache as warm (:func:`lfcs.kernels.is_warm`).
``tests/test_kernels_warm.py`` checks that every kernel module is compiled by it.
"""

from __future__ import annotations

import hashlib
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from lfcs import kernels

__all__ = ["warm_kernels", "recipe", "compiled_after_warmup"]

ROOT = Path(__file__).resolve().parents[2]
MAPS = ROOT / "maps"


#: a pipeline of the other motion model and matcher (the rest: the defaults)
_OTHER_PIPELINE = """\
[matcher]
name = "mahalanobis-nn"
[motion]
name = "diff-drive"
"""


def _commands(work: Path) -> list[list[str]]:
    m, walk = str(work / "map.json"), str(MAPS / "office-walk.jsonl.gz")
    other = work / "other-pipeline.toml"
    other.write_text(_OTHER_PIPELINE)
    return [
        ["convert", str(MAPS / "office.dxf"), "--layer-config", str(MAPS / "office-layers.toml"),
         "-o", m],
        # extraction, JCBB, the odometry model, EKF, the recording
        ["run", "--map", m, "--log", walk, "--height", "2.0",
         "--config", str(MAPS / "pipeline.toml"), "--out", str(work / "walk.csv"),
         "--mcap", str(work / "walk.mcap")],
        # the nearest-neighbour matcher, the diff-drive model, a recording with its truth
        ["run", "--map", m, "--log", walk, "--height", "2.0", "--config", str(other),
         "--out", str(work / "other.csv"), "--mcap", str(work / "other.mcap"),
         "--truth", str(MAPS / "office-walk-truth.csv"), "-q"],
        # the audit's envelope (--outdoors; a coarse grid: the kernels, not the figures)
        ["audit", m, "--height", "2.0", "--resolution", "1.0", "--outdoors", "--json",
         str(work / "audit.json"), "-q"],
        # ray casting, the crowd, the scanner: one laser, then two on one robot
        ["simulate", m, "--height", "0.3", "-o", str(work / "sim.jsonl"), "--truth",
         str(work / "sim-truth.csv"), "--people", "5", "--seconds", "3", "--seed", "1"],
        ["simulate", m, "--height", "0.3", "--second-height", "1.0", "--second-log",
         str(work / "sim2.jsonl"), "-o", str(work / "sim1.jsonl"), "--truth",
         str(work / "sim2-truth.csv"), "--people", "2", "--seconds", "1", "--seed", "1"],
    ]


def recipe() -> str:
    """A digest of this module: a changed warm-up warms the cache again."""
    return hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:16]


def warm_kernels(timeout: float = 3600.0) -> float | None:
    """Compile every kernel into the cache unless it is warm (by this warm-up); the
    seconds it took, or ``None`` when there was nothing to do.  Raises ``RuntimeError``
    if a command fails.

    The cache is emptied first, so that the stamp's list of kernels
    (:func:`lfcs.kernels.warm_stamp`) is what these commands compiled.
    """
    if kernels.is_warm(recipe()) or not (MAPS / "office-walk.jsonl.gz").is_file():
        return None
    t0 = time.monotonic()
    kernels.clear_cache()
    with tempfile.TemporaryDirectory(prefix="lfcs-warmup-") as tmp:
        for args in _commands(Path(tmp)):
            proc = subprocess.run([sys.executable, "-m", "lfcs.cli.main", *args],
                                  capture_output=True, text=True, timeout=timeout,
                                  stdin=subprocess.DEVNULL)
            if proc.returncode != 0:
                raise RuntimeError(f"kernel warm-up: lfcs {args[0]} failed: {proc.stderr[-500:]}")
    kernels.mark_warm(recipe())
    return time.monotonic() - t0


def compiled_after_warmup() -> list[str]:
    """The kernels (index files) compiled or given a new signature since the warm stamp:
    what the warm-up missed (empty without a stamp)."""
    stamp = kernels.warm_stamp()
    if stamp is None:
        return []
    return sorted(name for name, mtime in kernels.cached_kernels().items() if mtime > stamp[2])
