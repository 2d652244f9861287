"""Opening input files: the one place that maps OS errors to :class:`InputError`.

Gzip is detected by its magic bytes, not by the file name.
"""

from __future__ import annotations

import gzip
from pathlib import Path

from lfcs.errors import InputError

__all__ = ["read_bytes", "open_text", "is_number", "GZIP_MAGIC"]

GZIP_MAGIC = b"\x1f\x8b"


def _os_error(path: Path, exc: OSError) -> InputError:
    if isinstance(exc, FileNotFoundError):
        return InputError(path, "no such file")
    if isinstance(exc, IsADirectoryError):
        return InputError(path, "is a directory, not a file")
    return InputError(path, f"cannot read: {exc.strerror or exc}")


def read_bytes(path) -> bytes:
    """The whole file, or :class:`InputError` naming it."""
    path = Path(path)
    try:
        return path.read_bytes()
    except OSError as exc:
        raise _os_error(path, exc) from None


def open_text(path, *, encoding: str = "utf-8", errors: str = "strict"):
    """Open a plain or gzipped text file for streaming (universal newlines).

    Parameters
    ----------
    path : str or Path
    encoding, errors : str
        As for :func:`open`.

    Returns
    -------
    io.TextIOBase
        Close it (use ``with``).
    """
    path = Path(path)
    try:
        with open(path, "rb") as raw:
            magic = raw.read(2)
        if magic == GZIP_MAGIC:
            return gzip.open(path, "rt", encoding=encoding, errors=errors)
        return open(path, "rt", encoding=encoding, errors=errors)
    except OSError as exc:
        raise _os_error(path, exc) from None


def is_number(text: str) -> bool:
    """Whether ``float(text)`` succeeds."""
    try:
        float(text)
    except ValueError:
        return False
    return True
