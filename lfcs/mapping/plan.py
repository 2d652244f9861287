"""A floor plan as read from a file, before it becomes a :class:`~lfcs.linemap.LineMap`.

Plan readers (DXF, segments JSON, third-party formats) return a :class:`Plan`:
plain segments in metres with their per-segment attributes and the reader's
counts.  Conversion (clean-up, orientation, covariances) is done by
:mod:`lfcs.mapping.convert` on this value, whichever reader produced it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field

from lfcs.mapping.map_covariance import DEFAULT_SIGMA
from lfcs.models import StrictModel

__all__ = ["Plan", "FACES", "PlanReadOptions"]

#: Values of ``Plan.faces``: side(s) of ``start -> end`` where free space lies;
#: ``"auto"`` leaves it to orientation from geometry.
FACES = ("left", "right", "both", "auto")


@dataclass(eq=False)
class Plan:
    """Segments of a floor plan, in metres.

    Attributes
    ----------
    segments : ndarray, shape (N, 2, 2)
        ``segments[i] = [[x0, y0], [x1, y1]]``, metres, plan frame.
    layer, handle : ndarray of str, shape (N,)
        Source layer and entity handle (``""`` when none).
    z : ndarray, shape (N, 2)
        Height interval ``[z_min, z_max]``, metres, ``+-inf`` unbounded.
    transparent : ndarray of bool, shape (N,)
    faces : ndarray of str, shape (N,)
        One of :data:`FACES`.
    sigma : ndarray, shape (N,)
        As-built endpoint standard deviation, metres.
    units : str
        The unit the source coordinates were read in (before scaling).
    units_source : str
        Where ``units`` came from (``"$INSUNITS"``, ``"file"``, ``"--units"``,
        ``"default"``).
    scale : float
        Metres per source unit applied.
    counts : dict
        Reader statistics, e.g. ``{"read": {"LINE": 10}, "skipped": {"TEXT": 2}}``.
    layers : list of str
        All layers present in the source (for error messages).
    seeds : ndarray, shape (M, 2)
        Free-space seed points given in the source, metres.
    source : str
        The file it came from.
    rooms : list of dict
        Named free-space polygons given by the source (IFC spaces):
        ``{"name": str, "polygon": [[x, y], ...]}``, metres.
    labels : list of dict
        Text placed on the plan (DXF TEXT/MTEXT, every layer), which names the
        rooms it lies in: ``{"text": str, "at": [x, y], ...}``, metres.
    doors : ndarray, shape (D, 2, 2)
        The doors the reader found (door swings), each as its closed leaf:
        hinge -> far jamb across the doorway, metres.  Their symbols are not
        in ``segments`` (doorways are open); with ``doors="closed"`` the
        closed leaves are.
    """

    segments: np.ndarray
    layer: np.ndarray
    handle: np.ndarray
    z: np.ndarray
    transparent: np.ndarray
    faces: np.ndarray
    sigma: np.ndarray
    units: str = "m"
    units_source: str = "default"
    scale: float = 1.0
    counts: dict = field(default_factory=dict)
    layers: list = field(default_factory=list)
    seeds: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    source: str = ""
    rooms: list = field(default_factory=list)
    labels: list = field(default_factory=list)
    doors: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 2)))

    def __len__(self) -> int:
        return int(self.segments.shape[0])

    @classmethod
    def from_segments(cls, segments, **attrs) -> "Plan":
        """Build a plan, defaulting per-segment attributes.

        Defaults: layer ``"0"``, no handle, all heights, opaque, faces
        ``"auto"``, sigma 0.02 m.
        """
        seg = np.asarray(segments, float).reshape(-1, 2, 2)
        n = seg.shape[0]
        defaults = {
            "layer": np.full(n, "0", dtype=object),
            "handle": np.full(n, "", dtype=object),
            "z": np.tile([-np.inf, np.inf], (n, 1)),
            "transparent": np.zeros(n, bool),
            "faces": np.full(n, "auto", dtype=object),
            "sigma": np.full(n, DEFAULT_SIGMA),
        }
        for key, default in defaults.items():
            value = attrs.pop(key, None)
            defaults[key] = default if value is None else np.asarray(value, dtype=default.dtype)
        return cls(segments=seg, **defaults, **attrs)

    def select(self, mask) -> "Plan":
        """The plan restricted to segments where ``mask`` holds."""
        mask = np.asarray(mask)
        per_seg = ("segments", "layer", "handle", "z", "transparent", "faces", "sigma")
        out = {k: getattr(self, k)[mask] for k in per_seg}
        rest = {k: getattr(self, k) for k in ("units", "units_source", "scale", "counts",
                                               "layers", "seeds", "source", "rooms",
                                               "labels", "doors")}
        return Plan(**out, **rest)


class PlanReadOptions(StrictModel):
    """What the user asked of a plan reader (from ``lfcs convert`` options).

    Attributes
    ----------
    layers : list of str or None
        Glob patterns of layers to keep (``None``: all, subject to ``layer_config``).
    layer_config : object or None
        A ``lfcs.mapping.layers.LayerConfig`` (per-layer include/exclude, heights,
        transparency, as-built sigma).
    units : str or None
        Override of the file's declared unit (``m``, ``cm``, ``mm``, ``in``, ``ft``).
    sagitta : float
        Chord tolerance for flattening curves, metres.
    progress : callable or None
        ``progress(done, total)`` called while reading (entities).
    storey : str or None
        Building models (IFC): the storey, by name or index (``None``: the lowest
        storey that is not a foundation).
    heights : list of float or None
        Building models: scanning heights above the storey floor, metres, at
        which faces are wanted (``None``: every height of the storey).
    doors : str
        ``"open"``: door symbols (swings, leaves, door blocks, layers of role
        ``doors``) are left out, doorways open at every height; ``"closed"``:
        also each door's closed leaf across its doorway (0 to 2.1 m).
    """

    model_config = ConfigDict(arbitrary_types_allowed=True)

    layers: list[str] | None = None
    layer_config: object | None = None
    units: str | None = None
    sagitta: float = Field(0.01, gt=0)
    progress: object | None = None
    storey: str | None = None
    heights: list[float] | None = None
    doors: Literal["open", "closed"] = "open"
