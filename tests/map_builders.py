"""Exact synthetic maps for tests: polygons of faces joined into a LineMap."""

from __future__ import annotations

import numpy as np

from lfcs.linemap import LineMap
from lfcs.simulation.simple import polygon_faces


def polygon(vertices, inward=True):
    """``(start, end, normal)`` of a counter-clockwise polygon (free inside when ``inward``)."""
    return polygon_faces(vertices, inward=inward)


def rect(x0, y0, x1, y1, inward=True):
    """An axis-aligned rectangle's faces."""
    return polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], inward)


def faces(*parts, **kw):
    """A LineMap of several ``(start, end, normal)`` parts."""
    return LineMap.from_faces(np.concatenate([p[0] for p in parts]),
                              np.concatenate([p[1] for p in parts]),
                              np.concatenate([p[2] for p in parts]), **kw)
