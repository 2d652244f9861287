"""Opening and decoding input files: the one place that maps OS, gzip and encoding errors
to :class:`InputError`.

Every text reader decodes through :func:`decode_text` (whole files,
:func:`read_text`) or :class:`TextLines` (streamed lines, :func:`open_text`).
Text is UTF-8; a leading byte-order mark is dropped.  A byte sequence that is
not UTF-8 is ``FILE: line N: not UTF-8 text (byte 0xff at offset K)`` and a
NUL byte (binary data) ``FILE: line N: not text (NUL byte at offset K)``: N
counts lines from 1 (``\\n``, ``\\r\\n`` or a lone ``\\r`` ends one), K bytes
from 0, both in the decompressed stream of a gzipped file.  Gzip is detected
by its magic bytes, not by the file name; a damaged or truncated stream is
``FILE: line N: truncated or corrupt gzip data (...)``.  A streamed line
longer than the ``line_bytes`` limit (:mod:`lfcs.limits`) is refused before
it is held in memory whole.
"""

from __future__ import annotations

import gzip
import re
import zlib
from pathlib import Path

from lfcs.errors import InputError

__all__ = ["read_bytes", "read_text", "decode_text", "open_text", "TextLines", "is_number",
           "valid_text", "GZIP_MAGIC"]

GZIP_MAGIC = b"\x1f\x8b"
_LINES = re.compile(r"[^\r\n]*(?:\r\n|\r|\n)|[^\r\n]+")
_SURROGATE = re.compile("[\ud800-\udfff]")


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


def _line_breaks(data: bytes) -> int:
    """Line ends in ``data`` (``\\n``, ``\\r\\n``, lone ``\\r``)."""
    return data.count(b"\n") + data.count(b"\r") - data.count(b"\r\n")


def decode_text(data: bytes, path, *, offset: int = 0, line: int = 1) -> str:
    """``data`` as UTF-8 text, or :class:`InputError` naming the line and the byte.

    Parameters
    ----------
    data : bytes
        The file's bytes (or one line of them).
    path : str or Path or None
        The file, for the message.
    offset, line : int
        Where ``data`` starts in the file: byte offset (from 0) and line number (from 1).
        At offset 0 a byte-order mark is dropped.
    """
    try:
        text, bad = data.decode("utf-8"), len(data)
    except UnicodeDecodeError as exc:
        text, bad = "", exc.start
    nul = data.find(b"\0", 0, bad)
    if nul >= 0:
        raise InputError(path, f"line {line + _line_breaks(data[:nul])}: not text (NUL byte "
                               f"at offset {offset + nul}; a binary file?)")
    if bad < len(data):
        raise InputError(path, f"line {line + _line_breaks(data[:bad])}: not UTF-8 text "
                               f"(byte 0x{data[bad]:02x} at offset {offset + bad})")
    return text[1:] if offset == 0 and text.startswith("\ufeff") else text


def read_text(path) -> str:
    """The whole of a plain (not gzipped) text file, decoded by :func:`decode_text`."""
    data = read_bytes(path)
    if data[:2] == GZIP_MAGIC:
        raise InputError(path, "is gzip-compressed; decompress it first")
    return decode_text(data, path)


class TextLines:
    """The lines of a plain or gzipped text file, read, decoded and checked one at a time.

    Iterate it inside ``with`` (:func:`open_text`); each line keeps its end
    (``\\n``, ``\\r\\n`` or ``\\r``), as :func:`open` with ``newline=""``, so
    :mod:`csv` can read it.  ``line`` is the number of the last line returned.
    """

    def __init__(self, path: Path, raw, stream):
        from lfcs.limits import limit

        self.path, self.line = path, 0
        self._raw, self._stream = raw, stream
        self._offset, self._pending = 0, []
        self._cap = limit("line_bytes")

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()

    def close(self) -> None:
        self._stream.close()
        self._raw.close()

    def __iter__(self):
        return self

    def __next__(self) -> str:
        if not self._pending:
            raw = self._read()
            if not raw:
                raise StopIteration
            text = decode_text(raw, self.path, offset=self._offset, line=self.line + 1)
            self._offset += len(raw)
            if "\r" not in text.removesuffix("\r\n"):
                self.line += 1
                return text
            self._pending = _LINES.findall(text)[::-1]  # lone CRs end lines too
        self.line += 1
        return self._pending.pop()

    def _read(self) -> bytes:
        try:
            raw = self._stream.readline(self._cap + 1)
        except (OSError, EOFError, zlib.error) as exc:  # gzip.BadGzipFile is an OSError
            raise InputError(self.path, f"line {self.line + 1}: truncated or corrupt gzip "
                                        f"data ({exc})") from None
        if len(raw) > self._cap:
            from lfcs.limits import LimitError

            raise LimitError(self.path, "line_bytes", len(raw), f"line {self.line + 1}")
        return raw


def open_text(path) -> TextLines:
    """Stream the lines of a plain or gzipped UTF-8 text file (:class:`TextLines`).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    TextLines
        Close it (use ``with``).
    """
    path = Path(path)
    try:
        raw = open(path, "rb")
    except OSError as exc:
        raise _os_error(path, exc) from None
    try:
        magic = raw.read(2)
        raw.seek(0)
    except OSError as exc:
        raw.close()
        raise _os_error(path, exc) from None
    stream = gzip.GzipFile(fileobj=raw, mode="rb") if magic == GZIP_MAGIC else raw
    return TextLines(path, raw, stream)


def valid_text(text: str) -> str:
    """``text`` with what no UTF-8 output can hold as U+FFFD.

    Bytes a reader could not decode, kept as lone surrogates
    (``surrogateescape``: ezdxf's layer names, file names in ``sys.argv``),
    are decoded as UTF-8 where they are (a layer ``w\\xbclls`` becomes
    ``w\\ufffdlls``); any other lone surrogate (a JSON ``"\\ud800"``) is
    replaced.
    """
    if not _SURROGATE.search(text):
        return text
    try:
        return text.encode("utf-8", "surrogateescape").decode("utf-8", "replace")
    except UnicodeEncodeError:
        return _SURROGATE.sub("\ufffd", text)


def is_number(text: str) -> bool:
    """Whether ``float(text)`` succeeds."""
    try:
        float(text)
    except ValueError:
        return False
    return True
