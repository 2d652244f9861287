"""Layer selection and per-layer settings of a floor plan.

A layer config file (TOML, YAML or JSON) maps layer-name patterns to what a
plan reader does with the entities on matching layers::

    [defaults]
    include = true
    sigma = 0.02

    [[layer]]
    pattern = "wall*"
    z = [0.0, 3.0]

    [[layer]]
    pattern = "glass*"
    z = [0.0, 2.5]
    transparent = true

    [[layer]]
    pattern = "text*"
    include = false

Rules are tried in order and the first whose glob ``pattern`` matches the
layer name (case-insensitive, :func:`fnmatch.fnmatchcase` on lower-cased
names) wins.  A matching rule includes its layers unless it says
``include = false``; the ``z``, ``transparent`` and ``sigma`` it leaves out
come from ``defaults``, and ``defaults.include`` decides for layers no rule
matches.  Heights are
metres, ``sigma`` is the as-built endpoint standard deviation in metres.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from fnmatch import fnmatchcase
from typing import Literal

from typing import Annotated

from pydantic import ConfigDict, Field, field_validator

from lfcs.mapping.map_covariance import DEFAULT_SIGMA  # default as-built endpoint sigma, metres
from lfcs.mapping.roles import ROLES
from lfcs.models import StrictModel

__all__ = [
    "LayerRule",
    "LayerDefaults",
    "LayerConfig",
    "LayerSettings",
    "DEFAULT_SIGMA",
    "matches_any",
    "read_layer_config",
    "glob_escape",
    "format_layer_config",
]

Role = Literal[ROLES]  # type: ignore[valid-type]

#: a height of a ``z`` interval, metres: an infinity is allowed on purpose (``z = [-inf, inf]``,
#: every height; TOML writes ``inf``), NaN is refused by :func:`_check_interval`; every other
#: float of these models is finite (:class:`~lfcs.models.StrictModel`)
Height = Annotated[float, Field(allow_inf_nan=True)]


def _check_interval(value):
    if value is None:
        return value
    lo, hi = value
    if math.isnan(lo) or math.isnan(hi):
        raise ValueError("z must not be NaN")
    if lo > hi:
        raise ValueError(f"z_min {lo} is above z_max {hi}")
    return value


class LayerDefaults(StrictModel):
    """Settings for layers no rule matches (and for what rules leave out)."""

    include: bool = Field(True, description="Read entities on these layers.")
    z: tuple[Height, Height] | None = Field(
        None, description="Height interval [z_min, z_max] in metres; omitted: the entity's "
                          "elevation/thickness, else all heights.")
    transparent: bool = Field(False, description="The layer is glass (transparent to the laser).")
    sigma: float = Field(DEFAULT_SIGMA, gt=0, le=10.0,
                         description="As-built endpoint standard deviation, metres.")

    @field_validator("z")
    @classmethod
    def _valid_z(cls, value):
        return _check_interval(value)


class LayerRule(StrictModel):
    """One ``[[layer]]`` rule: a glob pattern and the settings it imposes."""

    pattern: str = Field(..., min_length=1, description="Glob on the layer name, case-insensitive.")
    include: bool = Field(True, description="Read entities on matching layers (a matching "
                                            "rule includes unless it says false).")
    z: tuple[Height, Height] | None = Field(None, description="Height interval [z_min, z_max], "
                                                            "metres.")
    transparent: bool | None = Field(None, description="Matching layers are glass.")
    sigma: float | None = Field(None, gt=0, le=10.0,
                                description="As-built endpoint standard deviation, metres.")
    role: Role | None = Field(None, description="What the layer holds (lfcs layers suggests "
                                                "it): walls, doors, windows, glass, furniture, "
                                                "annotation, unknown. On a doors layer every "
                                                "entity is a door symbol: an opening.")

    @field_validator("z")
    @classmethod
    def _valid_z(cls, value):
        return _check_interval(value)

    def matches(self, layer: str) -> bool:
        """Whether this rule's pattern matches ``layer`` (case-insensitive)."""
        return fnmatchcase(layer.lower(), self.pattern.lower())


@dataclass(frozen=True)
class LayerSettings:
    """What applies to one layer after resolving the rules.

    Attributes
    ----------
    include : bool
    z : tuple of float or None
        Height interval, metres; ``None``: take the entity's own.
    transparent : bool
    sigma : float
        Metres.
    rule : int or None
        Index of the rule that matched (``None``: defaults).
    role : str or None
        The matching rule's ``role`` (``None``: none given).
    """

    include: bool
    z: tuple | None
    transparent: bool
    sigma: float
    rule: int | None
    role: str | None = None


class LayerConfig(StrictModel):
    """A layer config file: ``defaults`` and ordered ``[[layer]]`` rules."""

    model_config = ConfigDict(populate_by_name=True)

    schema_uri: str | None = Field(None, alias="$schema")
    defaults: LayerDefaults = Field(default_factory=LayerDefaults)
    rules: list[LayerRule] = Field(default_factory=list, alias="layer",
                                   description="Ordered rules; the first match wins.")

    def settings(self, layer: str) -> LayerSettings:
        """Resolve the settings of ``layer`` (first matching rule, then defaults)."""
        base = self.defaults
        for index, rule in enumerate(self.rules):
            if rule.matches(layer):
                return LayerSettings(
                    include=rule.include,
                    z=base.z if rule.z is None else rule.z,
                    transparent=base.transparent if rule.transparent is None else rule.transparent,
                    sigma=base.sigma if rule.sigma is None else rule.sigma,
                    rule=index, role=rule.role)
        return LayerSettings(base.include, base.z, base.transparent, base.sigma, None)

    def resolve(self, layers) -> dict[str, LayerSettings]:
        """``{layer: LayerSettings}`` for each distinct name in ``layers``."""
        return {name: self.settings(name) for name in dict.fromkeys(layers)}


def matches_any(layer: str, patterns) -> bool:
    """Whether ``layer`` matches one of the glob ``patterns`` (case-insensitive).

    ``patterns`` of ``None`` matches every layer.
    """
    if patterns is None:
        return True
    lower = layer.lower()
    return any(fnmatchcase(lower, p.lower()) for p in patterns)


def read_layer_config(path) -> LayerConfig:
    """Read a layer config file (``.toml``, ``.yaml``/``.yml`` or ``.json``).

    Raises
    ------
    lfcs.errors.InputError
        Unreadable file, bad syntax, or a value that fails validation (the
        message names the key and the value).
    """
    from lfcs.io.files.jsonfile import load_structured, validate_model

    return validate_model(LayerConfig, load_structured(path), path)


def glob_escape(name: str) -> str:
    """A glob pattern that matches exactly ``name`` (``*``, ``?`` and ``[`` bracketed)."""
    return "".join(f"[{c}]" if c in "*?[" else c for c in name)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    # a TOML basic string: JSON escapes the control characters but DEL
    return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")


def format_layer_config(rules, header: str = "", defaults: dict | None = None) -> str:
    """The TOML text of a layer config.

    Parameters
    ----------
    rules : iterable of (dict, str)
        Each ``[[layer]]`` rule's keys (``pattern`` first) and a comment line
        written above it (``""``: none).
    header : str
        Comment lines at the top (without ``#``).
    defaults : dict, optional
        The ``[defaults]`` table (default: ``include = true``, the default sigma).

    Returns
    -------
    str
        TOML that :func:`read_layer_config` reads back to the same rules.
    """
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    defaults = {"include": True, "sigma": DEFAULT_SIGMA} if defaults is None else defaults
    lines += ["[defaults]"] + [f"{k} = {_toml_value(v)}" for k, v in defaults.items()]
    for keys, comment in rules:
        comment = "".join(c if c.isprintable() else " " for c in comment)  # one comment line
        lines += [""] + ([f"# {comment}"] if comment else []) + ["[[layer]]"]
        lines += [f"{k} = {_toml_value(v)}" for k, v in keys.items()]
    return "\n".join(lines) + "\n"
