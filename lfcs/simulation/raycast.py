"""Ray casting against segments and circles together (walls, clutter, people).

:func:`cast_rays` runs the compiled kernel (:mod:`lfcs.kernels.raycast`: each
shape tested only against the rays of the angular interval it subtends);
:func:`cast_rays_reference` is its vectorized numpy reference (segments as in
:func:`lfcs.simulation.simple.raycast`, plus circles).  Both return the
distance to the first hit of each ray, so occlusion is exact.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cast_rays", "cast_rays_reference", "segment_distances", "segment_hits"]


def _as_arrays(starts, ends, centers, radii):
    f = np.ascontiguousarray
    return (f(np.asarray(starts, float).reshape(-1, 2)), f(np.asarray(ends, float).reshape(-1, 2)),
            f(np.asarray(centers, float).reshape(-1, 2)), f(np.asarray(radii, float).reshape(-1)))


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


def segment_distances(o, d, starts, ends):
    """Distance along each ray to the nearest segment, ``inf`` when none: the one
    ray-segment intersection of lfcs (numpy; the kernel's twin is compiled).

    Parameters
    ----------
    o : ndarray, shape (2,)
        Ray origin, metres.
    d : ndarray, shape (n, 2)
        Unit ray directions.
    starts, ends : ndarray, shape (N, 2)
        Segment end points, metres.

    Returns
    -------
    ndarray, shape (n,)
        Metres; a hit needs ``t > 1e-9`` (in front of the origin).
    """
    return segment_hits(o, d, starts, ends)[0]


def segment_hits(o, d, starts, ends):
    """:func:`segment_distances` and which segment each ray hits first.

    Returns
    -------
    distance : ndarray, shape (n,)
        Metres, ``inf`` when the ray hits nothing.
    index : ndarray of int, shape (n,)
        The segment hit first, ``-1`` when none.
    """
    n = d.shape[0]
    if starts.shape[0] == 0:
        return np.full(n, np.inf), np.full(n, -1, np.int64)
    p, e = (starts - o)[None], (ends - starts)[None]
    dd = d[:, None, :]
    denom = dd[..., 0] * e[..., 1] - dd[..., 1] * e[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (p[..., 0] * e[..., 1] - p[..., 1] * e[..., 0]) / denom
        u = (p[..., 0] * dd[..., 1] - p[..., 1] * dd[..., 0]) / denom
    hit = (np.abs(denom) > 1e-12) & (t > 1e-9) & (u >= 0.0) & (u <= 1.0)
    t = np.where(hit, t, np.inf)
    index = t.argmin(axis=1)
    distance = t[np.arange(n), index]
    return distance, np.where(np.isfinite(distance), index, -1)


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
