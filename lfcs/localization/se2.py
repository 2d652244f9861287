"""Planar rigid transforms ``(x, y, theta)`` (metres, radians), vectorized.

``compose(a, b)`` is ``a (+) b`` (``b`` expressed in the frame of ``a``),
``invert(a)`` is ``(-) a`` and ``between(a, b) = (-) a (+) b`` is the pose of
``b`` in the frame of ``a`` (the Freiburg relation of two scans).  All take
arrays of shape (3,) or (N, 3); angles are wrapped by
:func:`lfcs.geometry.wrap_angle`.  :func:`compose_pose` and
:func:`invert_pose` are the same on one pose as plain floats (a few times
faster, for per-scan use; angles not wrapped).  :func:`compose_jacobians` gives the
Jacobians of ``a (+) b`` with respect to both, :func:`frame_rotation` the rotation taking a
robot-frame ``(dx, dy, dtheta)`` to the map frame.
"""

from __future__ import annotations

import math

import numpy as np

from lfcs.geometry import wrap_angle

__all__ = ["compose", "invert", "between", "compose_pose", "invert_pose", "compose_jacobians",
           "frame_rotation"]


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


def frame_rotation(theta: float) -> np.ndarray:
    """``R (3, 3)`` taking a robot-frame ``(dx, dy, dtheta)`` to the map frame at heading
    ``theta`` (radians)."""
    c, s = math.cos(float(theta)), math.sin(float(theta))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def compose_jacobians(a, b):
    """Jacobians ``(J_a, J_b)``, each (3, 3), of ``a (+) b`` with respect to ``a`` and ``b``
    (single poses)."""
    c, s = math.cos(float(a[2])), math.sin(float(a[2]))
    dx, dy = float(b[0]), float(b[1])
    J_a = np.array([[1.0, 0.0, -s * dx - c * dy], [0.0, 1.0, c * dx - s * dy], [0.0, 0.0, 1.0]])
    return J_a, np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
