"""The one strict base of lfcs's pydantic models (file boundary and configs)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

__all__ = ["StrictModel"]


class StrictModel(BaseModel):
    """A model whose unknown keys are errors (``extra="forbid"``).

    Subclasses add to ``model_config`` (pydantic merges it), e.g.
    ``populate_by_name=True`` for models with aliases.
    """

    model_config = ConfigDict(extra="forbid")
