"""Atomic output: write to a temporary file beside the target, then rename.

A failed or interrupted write leaves no partial output, and the target is
replaced in one step (``os.replace``).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write", "atomic_write_text", "atomic_write_bytes", "atomic_outputs"]


@contextlib.contextmanager
def atomic_write(path, mode: str = "w", **open_kwargs):
    """Open a temporary file that becomes ``path`` when the block succeeds.

    Parameters
    ----------
    path : str or Path
        Final location; its directory must exist.
    mode : {"w", "wb"}
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    try:
        with os.fdopen(fd, mode, **open_kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def atomic_write_text(path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically; what UTF-8 cannot hold (a lone
    surrogate: a file name's undecodable bytes) as U+FFFD
    (:func:`~lfcs.io.files.textfile.valid_text`)."""
    from lfcs.io.files.textfile import valid_text

    with atomic_write(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(valid_text(text))


def atomic_write_bytes(path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_write(path, "wb") as fh:
        fh.write(data)


@contextlib.contextmanager
def atomic_outputs(*paths):
    """Stage several outputs and publish them together.

    Yields one temporary :class:`~pathlib.Path` per target (same directory);
    on success each is renamed onto its target, on error all are removed.
    Use it for multi-file outputs (PGM + YAML) and for writers that need a
    file name (matplotlib).
    """
    targets = [Path(p) for p in paths]
    temps = []
    try:
        for target in targets:
            fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix,
                                       dir=target.parent or ".")
            os.close(fd)
            temps.append(Path(tmp))
        yield temps
        for tmp, target in zip(temps, targets):
            os.chmod(tmp, 0o644)
            os.replace(tmp, target)
    except BaseException:
        for tmp in temps:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        raise
