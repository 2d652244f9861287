"""Compiled angle wrapping: the one wrap every numba kernel calls.

:func:`wrap_angle` is the scalar, compiled twin of
:func:`lfcs.geometry.wrap_angle` (same arithmetic, same ``[-pi, pi)``
interval; ``tests/test_kernels.py`` checks that they agree).  Numpy and Python
code calls :mod:`lfcs.geometry`; only kernels call this.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["wrap_angle"]

_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def wrap_angle(angle):
    """Wrap one angle to ``[-pi, pi)`` radians (compiled).

    Parameters
    ----------
    angle : float
        Radians.

    Returns
    -------
    float
        ``(angle + pi) mod 2 pi - pi``, the value of
        :func:`lfcs.geometry.wrap_angle`.
    """
    wrapped = (angle + math.pi) % _TWO_PI - math.pi
    if wrapped >= math.pi:  # just below -pi the mod rounds to 2 pi (see lfcs.geometry)
        wrapped -= _TWO_PI
    return wrapped
