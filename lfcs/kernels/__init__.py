"""Compiled inner loops (numba kernels) of the numeric core.

Every ``@njit`` function of lfcs lives in this package, so that importing
:mod:`lfcs` (and loading the plugin registries, ``lfcs --help``, ``lfcs
plugins``) never imports numba: the public modules (:mod:`lfcs.localization.ekf`,
:mod:`lfcs.localization.matching.nearest`, :mod:`lfcs.localization.motion.diffdrive`, :mod:`lfcs.scans.extract`) import their
kernel module on the first call that needs it.  This ``__init__`` imports
only the standard library.

Modules
-------
angles
    :func:`~lfcs.kernels.angles.wrap_angle`, the compiled twin of
    :func:`lfcs.geometry.wrap_angle` and the only angle wrap of the kernels.
ekf
    ``sequential_kernel``: sequential Joseph-form line updates behind
    :func:`lfcs.localization.ekf.update_indexed`.
matching
    ``match_kernel``: grid-indexed Mahalanobis nearest neighbour behind
    :meth:`lfcs.localization.matching.nearest.MahalanobisMatcher.match`.
motion
    ``predict_kernel``: odometry prediction behind
    :meth:`lfcs.localization.motion.diffdrive.DiffDriveModel.predict`.
recording, scene
    ``scan_messages``: one scan's Foxglove messages as protobuf bytes, with the
    geometry of its scenes (bands, matches, ellipse), behind
    :class:`lfcs.io.recording.mcap_writer.McapRecorder`; ``frame_messages``: MCAP
    message records and their index rows appended to an open chunk, behind
    :meth:`lfcs.io.recording.mcap_file.McapFile.add_many`.
segmentation
    ``extract_kernel``: split-and-merge behind :func:`lfcs.scans.extract.extract_lines`
    (its beam preprocessing in ``beams``).
raycast
    ``cast_culled`` (angular culling) and ``cast_kernel`` (brute force): first hits of
    rays on segments and circles behind :func:`lfcs.simulation.raycast.cast_rays`.
crowd
    ``crowd_step``: the walking, entering and leaving crowd of
    :class:`lfcs.simulation.people.Crowd`, and its cross-section by height.
scanner
    ``scan_batch``: crowd steps and noisy scans of many poses in one call, behind
    :func:`lfcs.simulation.scanner.scan_ranges`.
envelope
    ``covered_fraction``: the fraction of bearings faces cover around points, behind
    :func:`lfcs.audit.envelope.bounded_mask` (the audit's envelope).

Each kernel is tested against its numpy reference (``tests/test_ekf.py``,
``tests/test_matching.py``, ``tests/test_motion.py``, ``tests/test_extract.py``,
``tests/test_kernels.py``), and the same tests run once more with
``NUMBA_DISABLE_JIT=1`` (``tests/test_kernels_pure.py``): as plain Python the
kernels are bounds-checked and are the reference of the segmentation logic.

Kernels are compiled with ``cache=True``.  numba keys a kernel's cache on its
own source file only, but a kernel inlines the kernels it calls (the angle
wrap of :mod:`.angles` into every other); so this package keeps a digest of
all its sources beside the cache (``__pycache__/lfcs-kernels.digest``) and,
when a source changed, deletes the cached kernels before any is loaded
(:func:`invalidate_stale_cache`).  It imports nothing but the standard library.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

__all__ = ["invalidate_stale_cache", "is_cold", "is_warm", "mark_warm", "warm_stamp",
           "cached_kernels", "clear_cache", "COMPILE_SECONDS"]

_DIGEST_NAME = "lfcs-kernels.digest"
_WARM_NAME = "lfcs-kernels.warm"

#: CPU seconds compiling every kernel takes once on the development machine (a 2-core
#: x86-64; measured with ``NUMBA_CACHE_DIR`` empty); wall time grows with the load.
COMPILE_SECONDS = 75


def invalidate_stale_cache(source_dir: Path, cache_dir: Path) -> bool:
    """Delete numba's cached kernels in ``cache_dir`` if any ``*.py`` of ``source_dir``
    changed since the digest written there; returns whether it deleted.

    A cache directory that cannot be written is left alone (numba then
    recompiles in memory or uses its own per-user cache).
    """
    digest = hashlib.sha256()
    for source in sorted(source_dir.glob("*.py")):
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    stamp = cache_dir / _DIGEST_NAME
    try:
        if stamp.read_text() == digest.hexdigest():
            return False
    except OSError:
        pass
    try:
        cache_dir.mkdir(exist_ok=True)
        for cached in (*cache_dir.glob("*.nbi"), *cache_dir.glob("*.nbc")):
            cached.unlink(missing_ok=True)
        (cache_dir / _WARM_NAME).unlink(missing_ok=True)
        stamp.write_text(digest.hexdigest())
    except OSError:
        return False
    return True


_HERE = Path(__file__).resolve().parent
_CACHE = Path(os.environ.get("NUMBA_CACHE_DIR") or _HERE / "__pycache__")
invalidate_stale_cache(_HERE, _CACHE)


def is_cold() -> bool:
    """Whether no kernel is compiled in the cache yet (the first run compiles them)."""
    return not any(_CACHE.rglob("*.nbi"))


def cached_kernels() -> dict[str, float]:
    """``{index file name: modification time}`` of every kernel in the cache.

    numba writes one index file per kernel (``<module>.<function>-<line>.pyXY.nbi``)
    and rewrites it whenever the kernel gains a compiled signature.
    """
    out = {}
    for index in _CACHE.rglob("*.nbi"):
        try:
            out[index.name] = index.stat().st_mtime
        except OSError:
            continue
    return out


def clear_cache() -> None:
    """Delete every cached kernel and the warm stamp (the digest stays)."""
    try:
        for cached in (*_CACHE.rglob("*.nbi"), *_CACHE.rglob("*.nbc")):
            cached.unlink(missing_ok=True)
        (_CACHE / _WARM_NAME).unlink(missing_ok=True)
    except OSError:
        pass


def warm_stamp() -> tuple[str, list[str], float] | None:
    """``(recipe, index files, time)`` of the warm stamp, or ``None`` without one.

    ``recipe`` names what warmed the cache (:mod:`lfcs.testing.warmup` writes a
    digest of itself), the index files are the kernels the cache held then
    (:func:`cached_kernels`), ``time`` the stamp's modification time.
    """
    stamp = _CACHE / _WARM_NAME
    try:
        lines = stamp.read_text().splitlines()
        when = stamp.stat().st_mtime
    except OSError:
        return None
    if not lines or not lines[0].startswith("recipe "):
        return "", [], when
    return lines[0].removeprefix("recipe "), lines[1:], when


def is_warm(recipe: str | None = None) -> bool:
    """Whether every kernel was compiled into the cache (:func:`mark_warm` since the sources
    last changed), by ``recipe`` when given."""
    stamp = warm_stamp()
    return stamp is not None and (recipe is None or stamp[0] == recipe)


def mark_warm(recipe: str = "") -> None:
    """Stamp the cache as holding every kernel (:mod:`lfcs.testing.warmup` does, after
    running them all), with ``recipe`` and the kernels cached now; a change of any
    kernel source removes the stamp."""
    try:
        _CACHE.mkdir(parents=True, exist_ok=True)
        lines = [f"recipe {recipe}", *sorted(cached_kernels())]
        (_CACHE / _WARM_NAME).write_text("\n".join(lines) + "\n")
    except OSError:
        pass
