"""What walking DXF entities gives: flat arrays of 3-D segments, and the error of a bad entity.

:class:`Primitives` is the output of :class:`lfcs.io.plans.dxf_entities.EntityWalker`
(drawing units, the layout's own coordinates); :class:`BadEntity` names the
entity that cannot be turned into segments.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Primitives", "BadEntity"]



class BadEntity(Exception):
    """An entity with unusable data (non-finite coordinates, broken curve)."""

    def __init__(self, handle: str, dxftype: str, problem: str):
        self.handle, self.dxftype, self.problem = handle, dxftype, problem
        super().__init__(f"entity {handle} ({dxftype}): {problem}")


@dataclass
class Primitives:
    """Segments of one layout, drawing units.

    Attributes
    ----------
    start, end : ndarray, shape (N, 3)
        Segment endpoints.
    thick : ndarray, shape (N, 3)
        Extrusion vector times thickness (zeros: no thickness).
    layer : ndarray of object, shape (N,)
        Effective layer (``"0"`` still unresolved inside blocks).
    ent : ndarray of int, shape (N,)
        Index of the layout entity each segment came from.
    sub : ndarray of int, shape (N,)
        Index into ``sub_type`` of the block entity it came from, ``-1`` for
        the layout's own entities.
    ent_type, ent_layer, ent_handle : list of str
        Per layout entity.
    sub_type : list of str
        Per block entity (one per instance).
    skipped : list of tuple
        ``(dxftype, layer, ent)`` of entities not turned into segments; ``ent``
        is the layout entity (``-1`` inside nested blocks is kept as is).
    """

    start: np.ndarray
    end: np.ndarray
    thick: np.ndarray
    layer: np.ndarray
    ent: np.ndarray
    sub: np.ndarray
    ent_type: list = field(default_factory=list)
    ent_layer: list = field(default_factory=list)
    ent_handle: list = field(default_factory=list)
    sub_type: list = field(default_factory=list)
    skipped: list = field(default_factory=list)

    def __len__(self) -> int:
        return int(self.start.shape[0])
