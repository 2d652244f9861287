"""Strict JSON/TOML/YAML loading shared by every file reader.

Errors become :class:`~lfcs.errors.InputError` naming the file; NaN and
infinity literals are rejected (JSON has none; Python's parser accepts them).
"""

from __future__ import annotations

import json
from pathlib import Path

from pydantic import BaseModel, ValidationError

from lfcs.errors import InputError
from lfcs.io.textfile import read_bytes
from lfcs.registry import format_validation_error

__all__ = ["read_text", "load_json", "loads_json", "load_structured", "validate_model", "dump_json"]


def _no_constants(name):
    raise ValueError(f"{name} is not valid JSON")


def read_text(path) -> str:
    """File text as UTF-8, or :class:`InputError`."""
    path = Path(path)
    data = read_bytes(path)
    if not data.strip():
        raise InputError(path, "file is empty")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(path, f"not UTF-8 text (byte {exc.start}); binary file?") from None


def loads_json(text: str):
    """Parse JSON text strictly (``NaN``/``Infinity`` literals are ``ValueError``)."""
    return json.loads(text, parse_constant=_no_constants)


def load_json(path):
    """Parse a JSON file strictly."""
    text = read_text(path)
    try:
        return loads_json(text)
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
            return tomllib.loads(read_text(path))
        except tomllib.TOMLDecodeError as exc:
            raise InputError(path, f"invalid TOML: {exc}") from None
    if suffix in (".yaml", ".yml"):
        import yaml

        try:
            return yaml.safe_load(read_text(path))
        except yaml.YAMLError as exc:
            raise InputError(path, f"invalid YAML: {' '.join(str(exc).split())}") from None
    return load_json(path)


def validate_model(model: type[BaseModel], data, path):
    """Validate parsed data against ``model``; errors name the JSON path and value."""
    try:
        return model.model_validate(data)
    except ValidationError as err:
        raise InputError(path, format_validation_error(err)) from None


def dump_json(data) -> str:
    """Deterministic JSON text: 2-space indent, keys in given order, trailing newline.

    Floats are written with ``repr`` (shortest round-trip form), so
    write -> read -> write is byte-identical.
    """
    return json.dumps(data, indent=2, allow_nan=False, ensure_ascii=False) + "\n"
