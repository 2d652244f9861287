"""Vectorized geometry of oriented infinite lines and segments.

This module is the single place for angle wrapping and for conversions
between segments, oriented lines ``(rho, alpha)`` and implicit equations.

Conventions (REP-103): metres and radians, x forward/east, y left/north,
angles counter-clockwise.

An **oriented line** ``(rho, alpha)`` is the set of points ``p`` with
``p . u(alpha) = rho`` where ``u(alpha) = (cos alpha, sin alpha)`` points
*from free space into the surface*: seen from a sensor in front of the face,
``u`` is the direction of the perpendicular foot and ``rho > 0``.  The face's
unit **normal** (towards free space) is ``n = -u``.  ``(rho, alpha)`` and
``(-rho, alpha + pi)`` are the same infinite line with opposite orientations,
i.e. the two faces of a thin wall.

The **implicit equation** ``a x + b y + c = 0`` uses ``(a, b) = n`` and
``c = rho``, so ``a x + b y + c`` is the signed distance of ``(x, y)`` in
front of the face (positive on the free side), as in Eq. 7 of the paper.

Families
--------
angles
    :func:`wrap_angle`, :func:`angle_diff`
conversions
    :func:`segment_normals`, :func:`lines_from_segments`,
    :func:`lines_from_normals`, :func:`implicit_from_lines`,
    :func:`lines_from_implicit`, :func:`normals_from_alpha`
frames
    :func:`lines_to_frame`, :func:`lines_from_frame`,
    :func:`lines_to_frame_jacobians`, :func:`transform_points`
measures
    :func:`signed_distance`, :func:`segment_lengths`,
    :func:`project_on_line`
rays
    :func:`segment_hits`, :func:`segment_distances`: the one ray-segment
    intersection (numpy; :mod:`lfcs.kernels.raycast` is its compiled twin)
"""

from __future__ import annotations

import numpy as np

from lfcs.errors import GeometryError

__all__ = [
    "wrap_angle",
    "angle_diff",
    "segment_normals",
    "normals_from_alpha",
    "lines_from_segments",
    "lines_from_normals",
    "implicit_from_lines",
    "lines_from_implicit",
    "lines_to_frame",
    "lines_from_frame",
    "lines_to_frame_jacobians",
    "transform_points",
    "signed_distance",
    "segment_lengths",
    "project_on_line",
    "segment_hits",
    "segment_distances",
    "frozen_array",
]

TWO_PI = 2.0 * np.pi


def frozen_array(values, dtype=float) -> np.ndarray:
    """``values`` as a C-contiguous, read-only array of ``dtype`` (a view when it is one).

    The one layout of the inputs a compiled kernel only reads: numba compiles a
    kernel once per layout and writability of its arrays, so every caller (the
    extractor's lines, a test's fresh arrays) then shares one compiled signature.
    """
    out = np.ascontiguousarray(values, dtype=dtype).view()
    out.setflags(write=False)
    return out


def wrap_angle(angle):
    """Wrap angles to ``[-pi, pi)`` radians.

    Parameters
    ----------
    angle : float or array_like
        Angles in radians, any shape.

    Returns
    -------
    float or ndarray
        Same shape, wrapped.
    """
    wrapped = np.mod(np.asarray(angle, dtype=float) + np.pi, TWO_PI) - np.pi
    # just below -pi the mod rounds to 2 pi and gives +pi: keep the interval half-open
    wrapped = np.where(wrapped >= np.pi, wrapped - TWO_PI, wrapped)
    return wrapped if wrapped.ndim else float(wrapped)


def angle_diff(a, b):
    """Wrapped difference ``a - b`` in ``[-pi, pi)`` radians (broadcasts)."""
    return wrap_angle(np.subtract(a, b))


def segment_normals(starts, ends, *, on_degenerate: str = "raise"):
    """Unit left normals of segments ``start -> end``.

    Parameters
    ----------
    starts, ends : array_like, shape (N, 2)
        Endpoints in metres.
    on_degenerate : {"raise", "nan"}
        Policy for zero-length segments.

    Returns
    -------
    ndarray, shape (N, 2)
        ``(-dy, dx) / |d|``: the normal of free space lying on the left.
    """
    d = np.asarray(ends, float) - np.asarray(starts, float)
    length = np.hypot(d[..., 0], d[..., 1])
    bad = ~(length > 0)
    if bad.any():
        if on_degenerate == "raise":
            raise GeometryError(f"{int(bad.sum())} zero-length segment(s)")
        length = np.where(bad, np.nan, length)
    return np.stack([-d[..., 1], d[..., 0]], axis=-1) / length[..., None]


def normals_from_alpha(alpha):
    """Unit normals towards free space ``n = -(cos alpha, sin alpha)``, shape (..., 2)."""
    alpha = np.asarray(alpha, float)
    return -np.stack([np.cos(alpha), np.sin(alpha)], axis=-1)


def lines_from_normals(points, normals):
    """Oriented lines through ``points`` with free-space ``normals``.

    Parameters
    ----------
    points : array_like, shape (N, 2)
        A point of each line, metres.
    normals : array_like, shape (N, 2)
        Unit normals towards free space.

    Returns
    -------
    rho : ndarray, shape (N,)
        Signed distance parameter, metres.
    alpha : ndarray, shape (N,)
        Direction of ``u = -n``, radians in ``[-pi, pi)``.
    """
    p = np.asarray(points, float)
    n = np.asarray(normals, float)
    alpha = wrap_angle(np.arctan2(-n[..., 1], -n[..., 0]))
    rho = -(p[..., 0] * n[..., 0] + p[..., 1] * n[..., 1])
    return rho, np.asarray(alpha)


def lines_from_segments(starts, ends, free_side: str = "left"):
    """Oriented lines of segments whose free space lies on ``free_side``.

    Parameters
    ----------
    starts, ends : array_like, shape (N, 2)
        Endpoints in metres (non-degenerate).
    free_side : {"left", "right"}
        Side of ``start -> end`` where free space lies.

    Returns
    -------
    rho, alpha : ndarray, shape (N,)
    normals : ndarray, shape (N, 2)
    """
    n = segment_normals(starts, ends)
    if free_side == "right":
        n = -n
    elif free_side != "left":
        raise ValueError(f"free_side must be 'left' or 'right', not {free_side!r}")
    rho, alpha = lines_from_normals(starts, n)
    return rho, alpha, n


def implicit_from_lines(rho, alpha):
    """Implicit coefficients ``(a, b, c)`` of oriented lines, each shape (N,).

    ``a x + b y + c`` is the signed distance on the free side.
    """
    n = normals_from_alpha(alpha)
    return n[..., 0], n[..., 1], np.asarray(rho, float)


def lines_from_implicit(a, b, c):
    """Inverse of :func:`implicit_from_lines` (normalises ``(a, b)``)."""
    a, b, c = (np.asarray(v, float) for v in (a, b, c))
    norm = np.hypot(a, b)
    if np.any(~(norm > 0)):
        raise GeometryError("implicit line with a = b = 0")
    return c / norm, np.asarray(wrap_angle(np.arctan2(-b, -a)))


def lines_to_frame(rho, alpha, pose):
    """Express map-frame oriented lines in the frame of ``pose``.

    Parameters
    ----------
    rho, alpha : array_like, shape (N,)
        Lines in the map frame.
    pose : array_like, shape (3,)
        ``(x, y, theta)`` of the frame in the map, metres and radians.

    Returns
    -------
    rho_f, alpha_f : ndarray, shape (N,)
        ``rho - x cos(alpha) - y sin(alpha)`` and ``wrap(alpha - theta)``.
        ``rho_f > 0`` exactly when the frame origin is on the free side.
    """
    x, y, theta = (float(v) for v in pose)
    alpha = np.asarray(alpha, float)
    rho_f = np.asarray(rho, float) - x * np.cos(alpha) - y * np.sin(alpha)
    return rho_f, np.asarray(wrap_angle(alpha - theta))


def lines_from_frame(rho_f, alpha_f, pose):
    """Inverse of :func:`lines_to_frame`: frame lines back to the map."""
    x, y, theta = (float(v) for v in pose)
    alpha = np.asarray(wrap_angle(np.asarray(alpha_f, float) + theta))
    rho = np.asarray(rho_f, float) + x * np.cos(alpha) + y * np.sin(alpha)
    return rho, alpha


def lines_to_frame_jacobians(alpha, pose):
    """Jacobians of :func:`lines_to_frame`.

    Parameters
    ----------
    alpha : array_like, shape (N,)
        Map-frame line angles, radians.
    pose : array_like, shape (3,)

    Returns
    -------
    H : ndarray, shape (N, 2, 3)
        d(rho_f, alpha_f)/d(x, y, theta) = ``[[-cos a, -sin a, 0], [0, 0, -1]]``
        (Eq. 8 of the paper, with ``(a, b) = n``).
    J_line : ndarray, shape (N, 2, 2)
        d(rho_f, alpha_f)/d(rho, alpha) = ``[[1, x sin a - y cos a], [0, 1]]``.
    """
    x, y = float(pose[0]), float(pose[1])
    alpha = np.asarray(alpha, float)
    c, s = np.cos(alpha), np.sin(alpha)
    n = alpha.shape[0]
    H = np.zeros((n, 2, 3))
    H[:, 0, 0], H[:, 0, 1], H[:, 1, 2] = -c, -s, -1.0
    J = np.zeros((n, 2, 2))
    J[:, 0, 0] = J[:, 1, 1] = 1.0
    J[:, 0, 1] = x * s - y * c
    return H, J


def transform_points(points, pose):
    """Points in the frame of ``pose`` (shape (N, 2)) to the parent frame."""
    x, y, theta = (float(v) for v in pose)
    c, s = np.cos(theta), np.sin(theta)
    p = np.asarray(points, float)
    return np.stack([x + c * p[..., 0] - s * p[..., 1], y + s * p[..., 0] + c * p[..., 1]], -1)


def signed_distance(points, rho, alpha):
    """Signed distances (metres) of points from oriented lines, positive on the free side.

    Broadcasts ``points`` (..., 2) against ``rho``/``alpha`` (...).
    """
    p = np.asarray(points, float)
    alpha = np.asarray(alpha, float)
    return np.asarray(rho, float) - p[..., 0] * np.cos(alpha) - p[..., 1] * np.sin(alpha)


def segment_lengths(starts, ends):
    """Euclidean lengths of segments, metres, shape (N,)."""
    d = np.asarray(ends, float) - np.asarray(starts, float)
    return np.hypot(d[..., 0], d[..., 1])


def project_on_line(points, rho, alpha):
    """Coordinate (metres) of points along oriented lines.

    The axis is ``v = (-sin alpha, cos alpha)`` (``u`` turned by +90 deg);
    the perpendicular foot of the origin is at 0.
    """
    p = np.asarray(points, float)
    alpha = np.asarray(alpha, float)
    return -p[..., 0] * np.sin(alpha) + p[..., 1] * np.cos(alpha)


def segment_distances(o, d, starts, ends):
    """Distance along each ray to the nearest segment, ``inf`` when none (the first value
    of :func:`segment_hits`).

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
    """Where each ray first hits a segment, and which: the one ray-segment intersection.

    Parameters as :func:`segment_distances`; a hit needs ``t > 1e-9`` (in front of the
    origin), a ray parallel to a segment hits nothing.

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
