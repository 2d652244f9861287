"""The one strict base of lfcs's pydantic models (file boundary and configs)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

__all__ = ["StrictModel"]


class StrictModel(BaseModel):
    """A model whose unknown keys are errors (``extra="forbid"``) and whose floats are
    finite (``allow_inf_nan=False``: NaN and infinity refused at every boundary).

    Subclasses add to ``model_config`` (pydantic merges it), e.g.
    ``populate_by_name=True`` for models with aliases, ``frozen=True``; a model whose
    fields may hold an infinity on purpose (a height interval ``[-inf, inf]``) says so
    with ``allow_inf_nan=True`` and checks for NaN itself.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
