"""Ray casting against segments and circles together (walls, clutter, people).

:func:`cast_rays` runs the compiled kernel (:mod:`lfcs.kernels.raycast`: each
shape tested only against the rays of the angular interval it subtends);
:func:`cast_rays_reference` is its vectorized numpy reference (segments as in
:func:`lfcs.simulation.simple.raycast`, plus circles).  Both return the
distance to the first hit of each ray, so occlusion is exact.
"""

from __future__ import annotations

import numpy as np

from lfcs.geometry import segment_distances

__all__ = ["cast_rays", "cast_rays_reference"]


def _as_arrays(starts, ends, centers, radii):
    # writable C copies whoever gives them, as the scanner kernel passes its own: one
    # compiled signature of cast_culled
    return (np.array(starts, float).reshape(-1, 2), np.array(ends, float).reshape(-1, 2),
            np.array(centers, float).reshape(-1, 2), np.array(radii, float).reshape(-1))


def cast_rays(origin, angles, starts, ends, centers, radii) -> np.ndarray:
    """First-hit distance of each ray (compiled, angular culling).

    Parameters
    ----------
    origin : array_like, shape (2,)
        Ray origin, metres.
    angles : array_like, shape (n,)
        Ray directions in the map frame, radians.
    starts, ends : array_like, shape (S, 2)
        Opaque segments (both sides), metres.
    centers : array_like, shape (C, 2)
        Circle centres, metres.
    radii : array_like, shape (C,)
        Circle radii, metres.

    Returns
    -------
    ndarray, shape (n,)
        Metres; ``inf`` where the ray hits nothing.
    """
    from lfcs.kernels.raycast import cast_culled

    s, e, c, r = _as_arrays(starts, ends, centers, radii)
    a = np.ascontiguousarray(np.asarray(angles, float).reshape(-1))
    return cast_culled(float(origin[0]), float(origin[1]), a, s, e, c, r)


def _circle_distances(o, d, centers, radii):
    if centers.shape[0] == 0:
        return np.full(d.shape[0], np.inf)
    p = centers - o                                   # (C, 2)
    b = d @ p.T                                       # (n, C)
    c = (p * p).sum(1) - radii**2
    disc = b * b - c
    s = np.sqrt(np.maximum(disc, 0.0))
    t = np.where(b - s > 1e-9, b - s, b + s)
    return np.where((disc >= 0.0) & (t > 1e-9), t, np.inf).min(axis=1)


def cast_rays_reference(origin, angles, starts, ends, centers, radii) -> np.ndarray:
    """Numpy reference of :func:`cast_rays` (same parameters and result)."""
    s, e, c, r = _as_arrays(starts, ends, centers, radii)
    a = np.asarray(angles, float).reshape(-1)
    o = np.asarray(origin, float)
    d = np.stack([np.cos(a), np.sin(a)], -1)
    return np.minimum(segment_distances(o, d, s, e), _circle_distances(o, d, c, r))
