"""Planar rigid transforms ``(x, y, theta)`` (metres, radians), vectorized.

``compose(a, b)`` is ``a (+) b`` (``b`` expressed in the frame of ``a``),
``invert(a)`` is ``(-) a`` and ``between(a, b) = (-) a (+) b`` is the pose of
``b`` in the frame of ``a`` (the Freiburg relation of two scans).  All take
arrays of shape (3,) or (N, 3); angles are wrapped by
:func:`lfcs.geometry.wrap_angle`.
"""

from __future__ import annotations

import numpy as np

from lfcs.geometry import wrap_angle

__all__ = ["compose", "invert", "between"]


def compose(a, b) -> np.ndarray:
    """``a (+) b``: shape (3,) or (N, 3)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack([a[..., 0] + c * b[..., 0] - s * b[..., 1],
                     a[..., 1] + s * b[..., 0] + c * b[..., 1],
                     wrap_angle(a[..., 2] + b[..., 2])], axis=-1)


def invert(a) -> np.ndarray:
    """``(-) a``: the transform back, shape like ``a``."""
    a = np.asarray(a, float)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack([-c * a[..., 0] - s * a[..., 1], s * a[..., 0] - c * a[..., 1],
                     wrap_angle(-a[..., 2])], axis=-1)


def between(a, b) -> np.ndarray:
    """The pose of ``b`` in the frame of ``a``: ``(-) a (+) b``."""
    return compose(invert(a), b)
