"""Horizontal sections of triangle meshes: oriented plan faces at a height.

A building element (wall, column, window, ...) given as a closed triangle
mesh in world coordinates (metres) is cut with the plane ``z = h``; every cut
triangle gives one 2D segment, oriented so that the element's solid lies on
its right and free space on its **left** (from the triangle's outward normal,
i.e. its counter-clockwise winding).  :func:`cancel_coincident` then merges the
fragments that lie on one line and removes the parts of faces that touch an
opposite face (two abutting walls, a partition ending on an outer wall), so
only the faces that border free space remain.

:func:`union_outline` is the independent cross-check of that step: the
outline of the union of the elements' section polygons (shapely), which is
what the faces left by :func:`cancel_coincident` should add up to.

Numpy (and shapely for :func:`union_outline`); no file is touched.
"""

from __future__ import annotations

import numpy as np

__all__ = ["section_triangles", "outline_rectangle", "cancel_coincident", "band_levels",
           "union_outline", "DEFAULT_TOL"]

#: Tolerance of coincidence (metres) and of direction (radians / metre).
DEFAULT_TOL = 1e-3


def section_triangles(tri, h: float):
    """Cut triangles with the plane ``z = h``.

    Parameters
    ----------
    tri : array_like, shape (T, 3, 3)
        Triangle vertices ``tri[t, k] = (x, y, z)``, metres, counter-clockwise
        seen from outside the solid.
    h : float
        Height of the plane, metres.

    Returns
    -------
    segments : ndarray, shape (S, 2, 2)
        ``[[x0, y0], [x1, y1]]`` with the solid on the right, free space on the
        left; degenerate cuts (shorter than 1e-9 m) are dropped.
    index : ndarray of int, shape (S,)
        The triangle each segment came from.
    """
    tri = np.asarray(tri, float).reshape(-1, 3, 3)
    s = tri[:, :, 2] - h
    above = s >= 0.0
    n_above = above.sum(axis=1)
    cut = (n_above == 1) | (n_above == 2)
    t, s = tri[cut], s[cut]
    idx = np.flatnonzero(cut)
    above = above[cut]
    pts = np.empty((len(t), 2, 2))
    fill = np.zeros(len(t), int)
    for a, b in ((0, 1), (1, 2), (2, 0)):
        edge = above[:, a] != above[:, b]
        if not edge.any():
            continue
        w = s[edge, a] / (s[edge, a] - s[edge, b])
        p = t[edge, a, :2] + w[:, None] * (t[edge, b, :2] - t[edge, a, :2])
        rows = np.flatnonzero(edge)
        pts[rows, fill[rows]] = p
        fill[rows] += 1
    normal = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])[:, :2]
    d = pts[:, 1] - pts[:, 0]
    left = np.stack([-d[:, 1], d[:, 0]], axis=1)
    flip = np.einsum("ij,ij->i", left, normal) < 0
    pts[flip] = pts[flip, ::-1]
    keep = np.hypot(*d.T) > 1e-9
    return pts[keep], idx[keep]


def band_levels(z, lo: float, hi: float, tol: float = DEFAULT_TOL) -> np.ndarray:
    """Sorted distinct heights of ``z`` inside ``[lo, hi]``, with ``lo`` and ``hi``.

    Between two consecutive levels a mesh with vertical sides has one
    section; the levels are where it can change (sills, heads, tops).
    """
    z = np.asarray(z, float).ravel()
    z = np.concatenate([[lo, hi], z[(z > lo) & (z < hi)]])
    z = np.unique(np.round(z / tol) * tol)
    return z[np.concatenate([[True], np.diff(z) > tol])]


def _line_keys(seg, tol):
    d = seg[:, 1] - seg[:, 0]
    theta = np.arctan2(d[:, 1], d[:, 0])
    a = np.mod(theta, np.pi)
    sign = np.where(np.abs(np.mod(theta, 2 * np.pi) - a) < 1e-9, 1, -1)
    wrap = a > np.pi - tol / 100  # nearly pi: the same line as nearly 0
    a = np.where(wrap, a - np.pi, a)
    sign = np.where(wrap, -sign, sign)
    u = np.stack([np.cos(a), np.sin(a)], axis=1)
    c = u[:, 0] * seg[:, 0, 1] - u[:, 1] * seg[:, 0, 0]  # offset: cross(u, p)
    t = np.stack([np.einsum("ij,ij->i", seg[:, k], u) for k in (0, 1)], axis=1)
    # One key per line: direction (tolerance scaled to metres over 100 m) and offset.
    ka = np.round(a / (tol / 100)).astype(np.int64)
    kc = np.round(c / tol).astype(np.int64)
    return ka, kc, sign, np.sort(t, axis=1), a, c


def _group_runs(t, sign, label, want, tol):
    """Maximal runs along a line covered by side ``want`` and not by the other side."""
    edges = np.unique(t.ravel())
    if len(edges) < 2:
        return []
    mid = 0.5 * (edges[:-1] + edges[1:])
    cover = (t[:, :1] <= mid[None, :]) & (mid[None, :] <= t[:, 1:])
    mine = cover & (sign == want)[:, None]
    other = (cover & (sign != want)[:, None]).any(axis=0)
    keep = mine.any(axis=0) & ~other
    first = np.where(keep, np.argmax(mine, axis=0), -1)
    runs = []
    for i in np.flatnonzero(keep):
        lab = label[first[i]]
        if runs and edges[i] - runs[-1][1] <= tol and runs[-1][2] == lab:
            runs[-1][1] = edges[i + 1]
        else:
            runs.append([edges[i], edges[i + 1], lab])
    return runs


def cancel_coincident(segments, label=None, tol: float = DEFAULT_TOL):
    """Merge collinear faces and remove the parts covered by an opposite face.

    Parameters
    ----------
    segments : array_like, shape (N, 2, 2)
        Oriented faces (free space on the left), metres.
    label : array_like, shape (N,), optional
        A label per face (e.g. the element's class); a merged face takes the
        label of the first face covering it, and runs of different labels stay
        separate.
    tol : float
        Coincidence tolerance, metres.

    Returns
    -------
    segments : ndarray, shape (M, 2, 2)
        Faces with free space on the left, one per maximal run.
    label : ndarray, shape (M,)
    """
    seg = np.asarray(segments, float).reshape(-1, 2, 2)
    label = np.zeros(len(seg), int) if label is None else np.asarray(label, dtype=object)
    if not len(seg):
        return np.zeros((0, 2, 2)), np.asarray(label)[:0]
    ka, kc, sign, t, a, c = _line_keys(seg, tol)
    order = np.lexsort((kc, ka))
    keys = np.stack([ka[order], kc[order]], axis=1)
    new = np.concatenate([[True], np.any(np.diff(keys, axis=0) != 0, axis=1)])
    gid = np.empty(len(seg), int)
    gid[order] = np.cumsum(new) - 1
    lab_code = np.unique(label.astype(str), return_inverse=True)[1].ravel()
    n_g = int(gid.max()) + 1
    lo_lab = np.full(n_g, np.iinfo(np.int64).max)
    hi_lab = np.full(n_g, -1)
    np.minimum.at(lo_lab, gid, lab_code)
    np.maximum.at(hi_lab, gid, lab_code)
    slow = lo_lab != hi_lab
    fast = ~slow[gid]
    segs, labs = _fast_lines(t[fast], gid[fast], sign[fast], a[fast], c[fast], label[fast], tol)
    out_seg, out_lab = [segs], [labs]
    by = np.argsort(gid, kind="stable")
    bounds = np.searchsorted(gid[by], np.arange(n_g + 1))
    for gi in np.flatnonzero(slow):
        sg, sl = _slow_group(by[bounds[gi]:bounds[gi + 1]], t, sign, label, a, c, tol)
        out_seg.append(sg)
        out_lab.append(sl)
    return np.concatenate(out_seg), np.concatenate(out_lab).astype(label.dtype)


def _slow_group(g, t, sign, label, a, c, tol):
    """Runs of one line holding faces of both sides or several labels."""
    ag, cg = float(np.mean(a[g])), float(np.mean(c[g]))
    u = np.array([np.cos(ag), np.sin(ag)])
    n = np.array([-u[1], u[0]])
    out, labels = [], []
    for want in np.unique(sign[g]):
        for t0, t1, lab in _group_runs(t[g], sign[g], label[g], want, tol):
            if t1 - t0 <= tol:
                continue
            p, q = t0 * u + cg * n, t1 * u + cg * n
            out.append((p, q) if want == 1 else (q, p))
            labels.append(lab)
    return np.asarray(out, float).reshape(-1, 2, 2), np.asarray(labels, dtype=label.dtype)


def _fast_lines(t, gid, sign, a, c, label, tol):
    """Faces of lines with one label: each side's union minus the other side's.

    All lines at once: line ``g`` is shifted to ``g * span`` on one axis, the
    interval ends become +1/-1 events per side, and the elementary intervals
    covered by one side only are kept and joined when they touch.
    """
    if not len(t):
        return np.zeros((0, 2, 2)), label[:0]
    span = float(np.abs(t).max()) * 2 + 10.0
    off = gid * span
    side = (sign == -1).astype(int)
    x = np.concatenate([t[:, 0] + off, t[:, 1] + off])
    delta = np.concatenate([np.ones(len(t)), -np.ones(len(t))])
    sides = np.concatenate([side, side])
    order = np.argsort(x, kind="stable")
    x, delta, sides = x[order], delta[order], sides[order]
    cover = np.stack([np.cumsum(delta * (sides == k)) for k in (0, 1)], axis=1)[:-1] > 0.5
    lo, hi = x[:-1], x[1:]
    segs, labs = [], []
    n_g = int(gid.max()) + 1
    count = np.bincount(gid, minlength=n_g)
    a_g = np.bincount(gid, a, n_g) / np.maximum(count, 1)
    c_g = np.bincount(gid, c, n_g) / np.maximum(count, 1)
    lab_g = np.empty(n_g, dtype=label.dtype)
    lab_g[gid] = label
    for k, want in ((0, 1), (1, -1)):
        keep = cover[:, k] & ~cover[:, 1 - k] & (hi - lo > 0)
        l0, l1 = lo[keep], hi[keep]
        if not len(l0):
            continue
        start = np.concatenate([[True], l0[1:] > l1[:-1] + tol])
        first = np.flatnonzero(start)
        r0, r1 = l0[first], np.maximum.reduceat(l1, first)
        g = np.round(0.5 * (r0 + r1) / span).astype(int)
        r0, r1 = r0 - g * span, r1 - g * span
        ok = r1 - r0 > tol
        g, r0, r1 = g[ok], r0[ok], r1[ok]
        u = np.stack([np.cos(a_g[g]), np.sin(a_g[g])], axis=1)
        n = np.stack([-u[:, 1], u[:, 0]], axis=1)
        p, q = r0[:, None] * u + c_g[g][:, None] * n, r1[:, None] * u + c_g[g][:, None] * n
        segs.append(np.stack([p, q] if want == 1 else [q, p], axis=1))
        labs.append(lab_g[g])
    if not segs:
        return np.zeros((0, 2, 2)), label[:0]
    return np.concatenate(segs), np.concatenate(labs)


def outline_rectangle(segments) -> np.ndarray:
    """The four faces of the rectangle around ``segments`` along their main direction.

    Used for a window or a glazed door: its frame, sashes and panes cut into
    many small pieces, while a laser meets one pane-sized obstacle.  The
    rectangle's axis is the length-weighted main direction of the segments
    (the mean of their doubled angles), so the long faces of the panes set it,
    even for sliding panes in staggered planes, where the point cloud's
    principal axis or the smallest rectangle would be tilted.

    Parameters
    ----------
    segments : array_like, shape (N, 2, 2)
        A section of one element, metres (N >= 1).

    Returns
    -------
    ndarray, shape (4, 2, 2)
        Faces traversed clockwise, so free space (outside) is on their left;
        empty when the section has no extent.
    """
    seg = np.asarray(segments, float).reshape(-1, 2, 2)
    d = seg[:, 1] - seg[:, 0]
    length = np.hypot(d[:, 0], d[:, 1])
    if not len(seg) or length.sum() <= 1e-12:
        return np.zeros((0, 2, 2))
    doubled = 2 * np.arctan2(d[:, 1], d[:, 0])
    angle = 0.5 * np.arctan2((length * np.sin(doubled)).sum(), (length * np.cos(doubled)).sum())
    u = np.array([np.cos(angle), np.sin(angle)])
    v = np.array([-u[1], u[0]])
    pts = seg.reshape(-1, 2)
    centre = pts.mean(axis=0)
    a, b = (pts - centre) @ u, (pts - centre) @ v
    if np.ptp(a) <= 1e-9 or np.ptp(b) <= 1e-9:
        return np.zeros((0, 2, 2))
    corners = [centre + x * u + y * v for x, y in ((a.min(), b.min()), (a.min(), b.max()),
                                                  (a.max(), b.max()), (a.max(), b.min()))]
    return np.array([[corners[k], corners[(k + 1) % 4]] for k in range(4)])


def union_outline(sections, tol: float = DEFAULT_TOL):
    """The outline of the union of several elements' sections (shapely).

    Each element's section (its closed cut outline) is polygonized, the
    polygons are united, and slits narrower than ``tol`` (two mitred wall ends
    a hair apart) are closed.  Its boundary length is the total length of the
    faces that border free space: the figure the faces left by
    :func:`cancel_coincident` should reach, by another method.

    Parameters
    ----------
    sections : iterable of array_like, shape (N_k, 2, 2)
        One section per element, metres.
    tol : float
        Width of the slits closed, metres.

    Returns
    -------
    shapely geometry
        The union (a polygon or multipolygon, possibly empty).
    """
    import shapely

    polys = []
    for seg in sections:
        seg = np.round(np.asarray(seg, float).reshape(-1, 2, 2), 9)
        if len(seg):
            parts = shapely.get_parts(shapely.polygonize(shapely.linestrings(seg)))
            polys += [p for p in parts if p.area > tol * tol]
    union = shapely.union_all(polys) if polys else shapely.Polygon()
    return union.buffer(tol / 2, join_style="mitre").buffer(-tol / 2, join_style="mitre")
