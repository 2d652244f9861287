"""The one strict base of lfcs's pydantic models (file boundary and configs), and the one
line a validation error becomes."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, ValidationError

__all__ = ["StrictModel", "format_validation_error"]


class StrictModel(BaseModel):
    """A model whose unknown keys are errors (``extra="forbid"``) and whose floats are
    finite (``allow_inf_nan=False``: NaN and infinity refused at every boundary).

    Subclasses add to ``model_config`` (pydantic merges it), e.g.
    ``populate_by_name=True`` for models with aliases, ``frozen=True``; a field that may
    hold an infinity on purpose (a height interval ``[-inf, inf]``) says so on its type,
    ``Annotated[float, Field(allow_inf_nan=True)]`` (:data:`lfcs.mapping.layers.Height`),
    and checks for NaN itself.  ``tests/test_strict_models.py`` checks that every model
    of lfcs is one of these (or is listed there with its reason).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


def format_validation_error(err: ValidationError, prefix: str = "") -> str:
    """One line naming the first bad location and value of a pydantic error."""
    first = err.errors()[0]
    loc = prefix
    for part in first.get("loc", ()):
        loc += f"[{part}]" if isinstance(part, int) else (f".{part}" if loc else str(part))
    value = first.get("input")
    shown = repr(value)
    if len(shown) > 60:
        shown = shown[:57] + "..."
    more = len(err.errors()) - 1
    tail = f" (and {more} more error{'s' * (more > 1)})" if more else ""
    where = f"{loc}: " if loc else ""
    return f"{where}{first['msg']} (got {shown}){tail}"
