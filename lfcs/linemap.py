"""The oriented line map: every wall face as an oriented infinite line.

:class:`LineMap` holds N faces as parallel arrays (array-first, like shapely
2); see :mod:`lfcs.geometry` for the ``(rho, alpha)`` convention.  It is a
pure value: readers and writers live in :mod:`lfcs.io`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from lfcs import geometry

__all__ = ["LineMap", "ALL_HEIGHTS", "label_array"]

#: Height interval meaning "exists at every height" (metres).
ALL_HEIGHTS = (-np.inf, np.inf)

_ARRAY_FIELDS = (
    "start", "end", "normal", "rho", "alpha", "covariance", "z",
    "layer", "handle", "transparent", "two_sided",
)


def label_array(values) -> np.ndarray:
    """A fresh unicode array of ``values`` (few distinct labels: converted once each)."""
    arr = np.asarray(values)
    if arr.dtype.kind == "U":
        return arr.copy()
    if not arr.size:
        return np.zeros(arr.shape, dtype="<U1")
    flat = arr.astype(object, copy=False).ravel()
    lookup: dict = {}
    codes = np.fromiter((lookup.setdefault(v, len(lookup)) for v in flat), np.intp, flat.size)
    return np.array([str(v) for v in lookup], dtype=str)[codes].reshape(arr.shape)


@dataclass(frozen=True, eq=False)
class LineMap:
    """N oriented map lines (wall faces) in the map frame.

    Attributes
    ----------
    start, end : ndarray, shape (N, 2)
        Segment endpoints, metres.  Free space lies on the side ``normal``
        points to.
    normal : ndarray, shape (N, 2)
        Unit normal towards free space.
    rho, alpha : ndarray, shape (N,)
        Oriented line parameters (metres, radians), see :mod:`lfcs.geometry`.
    covariance : ndarray, shape (N, 2, 2)
        Covariance of ``(rho, alpha)``, square metres / radians.
    z : ndarray, shape (N, 2)
        Height interval ``[z_min, z_max]`` in metres (``+-inf`` unbounded).
    layer, handle : ndarray of str, shape (N,)
        Source layer and source entity handle (``""`` when unknown).
    transparent : ndarray of bool, shape (N,)
        Glass: the laser may see through it.
    two_sided : ndarray of bool, shape (N,)
        The face comes from a wall drawn as a single line (it has a twin).
    meta : dict
        Free-form provenance (source file, units, ...); not geometry.
    """

    start: np.ndarray
    end: np.ndarray
    normal: np.ndarray
    rho: np.ndarray
    alpha: np.ndarray
    covariance: np.ndarray
    z: np.ndarray
    layer: np.ndarray
    handle: np.ndarray
    transparent: np.ndarray
    two_sided: np.ndarray
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        n = np.asarray(self.start).reshape(-1, 2).shape[0]
        coerce = {
            "start": (float, (n, 2)), "end": (float, (n, 2)), "normal": (float, (n, 2)),
            "rho": (float, (n,)), "alpha": (float, (n,)),
            "covariance": (float, (n, 2, 2)), "z": (float, (n, 2)),
            "layer": (str, (n,)), "handle": (str, (n,)),
            "transparent": (bool, (n,)), "two_sided": (bool, (n,)),
        }
        for name, (dtype, shape) in coerce.items():
            value = getattr(self, name)
            arr = label_array(value) if dtype is str else np.asarray(value, dtype=dtype)
            arr = arr.reshape(shape)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    # ------------------------------------------------------------------ build
    @classmethod
    def from_faces(cls, start, end, normal, *, covariance=None, z=None, layer=None,
                   handle=None, transparent=None, two_sided=None, meta=None):
        """Build a map from segments and their free-space normals.

        ``rho`` and ``alpha`` are computed; omitted attributes default to zero
        covariance, all heights, layer ``"0"``, no handle, opaque, one-sided.
        """
        start = np.asarray(start, float).reshape(-1, 2)
        n = start.shape[0]
        normal = np.asarray(normal, float).reshape(-1, 2)
        rho, alpha = geometry.lines_from_normals(start, normal)
        return cls(
            start=start, end=end, normal=normal, rho=rho, alpha=alpha,
            covariance=np.zeros((n, 2, 2)) if covariance is None else covariance,
            z=np.tile(ALL_HEIGHTS, (n, 1)) if z is None else z,
            layer=np.full(n, "0") if layer is None else layer,
            handle=np.full(n, "") if handle is None else handle,
            transparent=np.zeros(n, bool) if transparent is None else transparent,
            two_sided=np.zeros(n, bool) if two_sided is None else two_sided,
            meta=dict(meta or {}),
        )

    @classmethod
    def empty(cls, meta=None):
        """A map with no lines."""
        return cls.from_faces(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), meta=meta)

    @classmethod
    def concatenate(cls, maps, meta=None):
        """Join maps (attributes concatenated, ``meta`` of the first unless given)."""
        maps = list(maps)
        if not maps:
            return cls.empty(meta)
        parts = {k: np.concatenate([getattr(m, k) for m in maps]) for k in _ARRAY_FIELDS}
        return cls(**parts, meta=dict(maps[0].meta if meta is None else meta))

    # ----------------------------------------------------------------- access
    def __len__(self) -> int:
        return int(self.rho.shape[0])

    @property
    def lengths(self) -> np.ndarray:
        """Segment lengths, metres, shape (N,)."""
        return geometry.segment_lengths(self.start, self.end)

    @property
    def implicit(self):
        """Implicit coefficients ``(a, b, c)``, each shape (N,)."""
        return geometry.implicit_from_lines(self.rho, self.alpha)

    def extents(self):
        """``(xmin, ymin, xmax, ymax)`` of all endpoints, metres (NaN if empty)."""
        if not len(self):
            return (np.nan,) * 4
        pts = np.concatenate([self.start, self.end])
        return (*pts.min(axis=0).tolist(), *pts.max(axis=0).tolist())

    def select(self, mask) -> "LineMap":
        """The sub-map of lines where ``mask`` (bool or index array) holds."""
        mask = np.asarray(mask)
        return replace(self, **{k: getattr(self, k)[mask] for k in _ARRAY_FIELDS})

    def at_height(self, height: float) -> "LineMap":
        """The faces a horizontal scanning plane at ``height`` metres meets.

        A face exists at ``height`` when ``z_min <= height <= z_max``.
        """
        h = float(height)
        mask = (self.z[:, 0] <= h) & (h <= self.z[:, 1])
        out = self.select(mask)
        return replace(out, meta={**self.meta, "height": h})

    def with_meta(self, **meta) -> "LineMap":
        """A copy with ``meta`` updated."""
        return replace(self, meta={**self.meta, **meta})

    def equals(self, other: "LineMap") -> bool:
        """Exact equality of every array (``meta`` ignored)."""
        return all(np.array_equal(getattr(self, k), getattr(other, k)) for k in _ARRAY_FIELDS)

