"""Strict JSON/TOML/YAML loading shared by every file reader.

Errors become :class:`~lfcs.errors.InputError` naming the file; NaN and
infinity literals are rejected (JSON has none; Python's parser accepts them).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ValidationError

from lfcs.errors import InputError, LfcsError
from lfcs.io.files import textfile
from lfcs.limits import LimitError, limit
from lfcs.models import format_validation_error

__all__ = ["read_text", "load_json", "loads_json", "nesting_depth", "check_depth", "load_structured", "validate_model", "dump_json",
           "write_json"]


def _no_constants(name):
    raise ValueError(f"{name} is not valid JSON")


def read_text(path) -> str:
    """File text (:func:`lfcs.io.files.textfile.read_text`: UTF-8, line and byte of a bad
    one named), or :class:`InputError`; an empty file is one too."""
    text = textfile.read_text(path)
    if not text.strip():
        raise InputError(path, "file is empty")
    return text


_STRINGS = re.compile(r'"(?:[^"\\]|\\.)*"', re.S)


def nesting_depth(text: str) -> int:
    """Deepest ``[``/``{`` nesting of JSON text (string contents ignored), without parsing it."""
    codes = np.frombuffer(_STRINGS.sub('""', text).encode("utf-8", "surrogatepass"), np.uint8)
    step = (np.isin(codes, (0x5B, 0x7B)).astype(np.int64)
            - np.isin(codes, (0x5D, 0x7D)).astype(np.int64))
    return int(np.cumsum(step).max(initial=0))


def check_depth(data, path=None) -> None:
    """:class:`~lfcs.limits.LimitError` when parsed data (YAML, TOML) nests too deeply.

    Shared nodes (YAML aliases) are measured once but counted as often as
    they occur, so an alias bomb (a few lines that expand to billions of
    values) is refused instead of expanded.
    """
    cap, budget = limit("json_depth"), 1_000_000
    sizes: dict = {}

    def size(item, depth: int) -> int:
        if depth > cap:
            raise LimitError(path, "json_depth", depth, "nested lists/objects")
        if id(item) in sizes:
            return sizes[id(item)]
        children = item.values() if isinstance(item, dict) else item
        total = len(item) + sum(size(c, depth + 1) for c in children
                                if isinstance(c, (dict, list)))
        if total > budget:
            raise InputError(path, f"more than {budget:,} values once YAML aliases are "
                                   "expanded; refusing to expand them")
        sizes[id(item)] = total
        return total

    if isinstance(data, (dict, list)):
        size(data, 1)


def loads_json(text: str, path=None):
    """Parse JSON text strictly (``NaN``/``Infinity`` literals are ``ValueError``).

    Text nested deeper than the ``json_depth`` limit (:mod:`lfcs.limits`) is
    refused before parsing (:class:`~lfcs.limits.LimitError`).
    """
    cap = limit("json_depth")
    if text.count("[") + text.count("{") > cap:  # else it cannot be nested deeper than cap
        depth = nesting_depth(text)
        if depth > cap:
            raise LimitError(path, "json_depth", depth, "nested lists/objects")
    return json.loads(text, parse_constant=_no_constants)


def load_json(path):
    """Parse a JSON file strictly."""
    text = read_text(path)
    try:
        return loads_json(text, path)
    except ValueError as exc:
        msg = exc.msg if isinstance(exc, json.JSONDecodeError) else str(exc)
        where = f" at line {exc.lineno} column {exc.colno}" if isinstance(exc, json.JSONDecodeError) else ""
        raise InputError(path, f"invalid JSON{where}: {msg}") from None


def load_structured(path):
    """Parse TOML (``.toml``), YAML (``.yaml``/``.yml``) or JSON by suffix."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".toml":
        try:
            import tomllib
        except ModuleNotFoundError:  # Python 3.10
            import tomli as tomllib
        try:
            data = tomllib.loads(read_text(path))
        except tomllib.TOMLDecodeError as exc:
            raise InputError(path, f"invalid TOML: {' '.join(str(exc).split())}") from None
        except RecursionError:
            raise LimitError(path, "json_depth", limit("json_depth") + 1, "TOML") from None
        check_depth(data, path)
        return data
    if suffix in (".yaml", ".yml"):
        import yaml

        try:
            data = yaml.safe_load(read_text(path))
        except yaml.YAMLError as exc:
            raise InputError(path, f"invalid YAML: {' '.join(str(exc).split())}") from None
        except RecursionError:
            raise LimitError(path, "json_depth", limit("json_depth") + 1, "YAML") from None
        check_depth(data, path)
        return data
    return load_json(path)


def validate_model(model: type[BaseModel], data, path):
    """Validate parsed data against ``model``; errors name the JSON path and value."""
    try:
        return model.model_validate(data)
    except ValidationError as err:
        raise InputError(path, format_validation_error(err)) from None


def _encoder() -> json.JSONEncoder:
    """The one encoder of lfcs's JSON outputs: 2-space indent, no NaN, UTF-8 text."""
    return json.JSONEncoder(indent=2, allow_nan=False, ensure_ascii=False)


def _holds_blocks(value) -> bool:
    """Whether ``value`` is, or holds at any depth, block arrays (an ``array_blocks`` method)."""
    if hasattr(value, "array_blocks"):
        return True
    if isinstance(value, dict):
        return any(_holds_blocks(v) for v in value.values())
    return isinstance(value, (list, tuple)) and any(
        isinstance(v, (dict, list, tuple)) and _holds_blocks(v) for v in value)


def _pieces(value, encoder: json.JSONEncoder, pad: str = ""):
    """The JSON text of ``value`` indented by ``pad``, in pieces (see :func:`dump_json`).

    Plain data is the encoder's own pieces, re-indented (every newline in the
    encoder's text lies between values: strings escape theirs); dicts and lists
    holding block arrays are walked here in the encoder's layout.
    """
    blocks = hasattr(value, "array_blocks")
    if not blocks and not _holds_blocks(value):
        for piece in encoder.iterencode(value):
            yield piece.replace("\n", "\n" + pad) if pad else piece
        return
    keyed = blocks or isinstance(value, dict)
    items = value.array_blocks() if blocks else value.items() if keyed else ((0, v) for v in value)
    inner, empty = pad + "  ", True
    for key, item in items:
        if keyed and not isinstance(key, str):
            raise TypeError(f"a JSON object holding block arrays has a key {key!r} that is not text")
        yield (("{" if keyed else "[") + "\n" if empty else ",\n") + inner + (
            encoder.encode(key) + ": " if keyed else "")
        yield from (_block_array if blocks else _pieces)(item, encoder, inner)
        empty = False
    yield ("{}" if keyed else "[]") if empty else "\n" + pad + ("}" if keyed else "]")


def _block_array(blocks, encoder: json.JSONEncoder, pad: str):
    """A JSON array given block by block (lists of plain values), as the encoder writes it."""
    strip, empty = len(pad) + 2, True
    for block in blocks:
        if block:
            text = encoder.encode(block).replace("\n", "\n" + pad)  # "[" NL items NL pad "]"
            yield ("[" if empty else ",") + text[1:-strip]
            empty = False
    yield "[]" if empty else "\n" + pad + "]"


def dump_json(data) -> str:
    """Deterministic JSON text: 2-space indent, keys in given order, trailing newline.

    Floats are written with ``repr`` (shortest round-trip form), so
    write -> read -> write is byte-identical.  Text no UTF-8 file can hold (a
    lone surrogate: a file name's undecodable bytes on the command line, a
    JSON input's ``"\\ud800"``) is written as U+FFFD
    (:func:`~lfcs.io.files.textfile.valid_text`).

    A value with an ``array_blocks()`` method (block arrays, e.g. the audit
    report's :class:`~lfcs.audit.report.CellColumns`: ``(name, blocks)`` pairs,
    each block a list of plain JSON values) is written as an object of arrays,
    ``{"name": [...], ...}``, exactly as the same data held as lists would be,
    one block at a time.
    """
    try:
        text = "".join(_pieces(data, _encoder())) + "\n"
    except ValueError as exc:  # never write NaN/inf: a one-line error, not a traceback
        raise LfcsError(f"refusing to write a non-finite number (NaN or infinity) to a JSON "
                        f"output ({exc}); the input's values overflow") from None
    return textfile.valid_text(text)


_WRITE_CHUNKS = 1 << 16  # pieces of text joined per write: memory bounded, few writes
_WRITE_CHARS = 1 << 22  # or characters (a block array's piece is one block's text)


class _Surrogates(Exception):
    """A piece holds a lone surrogate: :func:`write_json` writes the whole text instead."""


def write_json(path, data) -> None:
    """Write ``dump_json(data)`` to ``path`` atomically without holding the whole text.

    The same bytes as ``atomic_write_text(path, dump_json(data))``: the
    encoder's pieces are written in batches, so a report of a million cells
    does not hold its text (and the encoder's list of pieces, several times
    the text) in memory; block arrays (see :func:`dump_json`) are taken from
    their source and written one block at a time.  Text with a lone surrogate (which
    :func:`~lfcs.io.files.textfile.valid_text` treats as a whole) falls back
    to the whole text.  A non-finite number raises the same
    :class:`~lfcs.errors.LfcsError` and leaves no file.
    """
    from lfcs.io.files.atomic import atomic_write, atomic_write_text

    def flush(fh, batch):
        text = "".join(batch)
        if textfile.valid_text(text) is not text:
            raise _Surrogates
        fh.write(text)
        batch.clear()

    try:
        with atomic_write(path, "w", encoding="utf-8", newline="\n") as fh:
            batch, size = [], 0
            for piece in _pieces(data, _encoder()):
                batch.append(piece)
                size += len(piece)
                if len(batch) >= _WRITE_CHUNKS or size >= _WRITE_CHARS:
                    flush(fh, batch)
                    size = 0
            batch.append("\n")
            flush(fh, batch)
    except _Surrogates:
        atomic_write_text(path, dump_json(data))
    except ValueError as exc:
        raise LfcsError(f"refusing to write a non-finite number (NaN or infinity) to a JSON "
                        f"output ({exc}); the input's values overflow") from None
