"""Planar rigid transforms ``(x, y, theta)`` (metres, radians), vectorized.

``compose(a, b)`` is ``a (+) b`` (``b`` expressed in the frame of ``a``),
``invert(a)`` is ``(-) a`` and ``between(a, b) = (-) a (+) b`` is the pose of
``b`` in the frame of ``a`` (the Freiburg relation of two scans).  All take
arrays of shape (3,) or (N, 3); angles are wrapped by
:func:`lfcs.geometry.wrap_angle`.  :func:`compose_pose` and
:func:`invert_pose` are the same on one pose as plain floats (a few times
faster, for per-scan use; angles not wrapped).
"""

from __future__ import annotations

import math

import numpy as np

from lfcs.geometry import wrap_angle

__all__ = ["compose", "invert", "between", "compose_pose", "invert_pose"]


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


def compose_pose(a, b) -> tuple[float, float, float]:
    """``a (+) b`` of two single poses, as floats (``theta`` not wrapped)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


def invert_pose(a) -> tuple[float, float, float]:
    """``(-) a`` of a single pose, as floats (``theta`` not wrapped)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-c * a[0] - s * a[1], s * a[0] - c * a[1], -a[2])
