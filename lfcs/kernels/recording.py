"""Compiled bytes of a recording: one scan's Foxglove messages, framed into MCAP records.

``scan_messages`` (:mod:`lfcs.io.recording.mcap_writer`) writes, in one call, the bytes of
the eight per-scan messages of a recording -- ``/tf``, ``/estimate``, ``/odometry``,
``/truth``, ``/scan``, ``/lines``, ``/matches``, ``/estimate/covariance`` -- into one buffer,
the same bytes as :mod:`lfcs.io.recording.foxglove_proto` (the reference; the tests compare
them byte for byte).  A length-delimited field is written with 3 bytes reserved for its
length and moved left once the length is known, so every varint is minimal.  Geometry from
:mod:`lfcs.kernels.scene`.  Metres, radians; keys are the Foxglove schemas' field numbers.

``frame_messages`` (:mod:`lfcs.io.recording.mcap_file`) appends, in one call, the records of
one time's messages (MCAP ``Message``: opcode ``0x05``, record length, channel id, sequence
0, log and publish time, the data; little-endian) to the chunk buffer, and their
``(channel, log time, offset in the chunk)`` to the message index arrays: what
:meth:`lfcs.io.recording.mcap_file.McapFile.add_many` did as a Python loop of
``struct.pack`` and slices, message by message.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lfcs.kernels.scene import band_mesh, ellipse_ring, heading_wedge, match_segments

__all__ = ["scan_messages", "MESSAGES", "frame_messages", "RECORD_HEADER"]

#: The messages of :func:`scan_messages`, in the order of its offsets.
MESSAGES = ("/tf", "/estimate", "/odometry", "/truth", "/scan", "/lines", "/matches",
            "/estimate/covariance")

_MAP = np.frombuffer(b"map", np.uint8)
_ODOM = np.frombuffer(b"odom", np.uint8)
_BASE = np.frombuffer(b"base_link", np.uint8)
_LASER = np.frombuffer(b"laser", np.uint8)
_LINES = np.frombuffer(b"lines", np.uint8)
_MATCHES = np.frombuffer(b"matches", np.uint8)
_COVARIANCE = np.frombuffer(b"covariance", np.uint8)
#: colours (r, g, b, a) of mcap_writer: segment, band, accepted, rejected, ellipse
_COLOURS = np.array([[1.0, 0.55, 0.0, 1.0], [1.0, 0.55, 0.0, 0.35], [0.1, 0.8, 0.2, 1.0],
                     [0.9, 0.1, 0.1, 1.0], [0.2, 0.4, 1.0, 1.0]])


@njit(cache=True)
def _varint(buf, p, v):
    while v >= 0x80:
        buf[p] = (v & 0x7F) | 0x80
        v >>= 7
        p += 1
    buf[p] = v
    return p + 1


@njit(cache=True)
def _f64(buf, p, key, v, scratch, raw):
    buf[p] = key
    scratch[0] = v
    for i in range(8):
        buf[p + 1 + i] = raw[i]
    return p + 9


@njit(cache=True)
def _open(buf, p, key):
    """Start a length-delimited field; its content starts at the returned ``p + 4``."""
    buf[p] = key
    return p + 4


@njit(cache=True)
def _close(buf, start, end):
    """Finish the field whose content is ``buf[start:end]`` (key at ``start - 4``)."""
    length = end - start
    p = _varint(buf, start - 3, length)
    if p != start:
        buf[p:p + length] = buf[start:end].copy()
    return p + length


@njit(cache=True)
def _text(buf, p, key, text):
    buf[p] = key
    buf[p + 1] = text.shape[0]
    buf[p + 2:p + 2 + text.shape[0]] = text
    return p + 2 + text.shape[0]


@njit(cache=True)
def _stamp(buf, p, sec, nanos):
    s = _open(buf, p, 0x0A)
    q = s
    if sec:
        buf[q] = 0x08
        q = _varint(buf, q + 1, sec)
    if nanos:
        buf[q] = 0x10
        q = _varint(buf, q + 1, nanos)
    return _close(buf, s, q)


@njit(cache=True)
def _vec_quat(buf, p, vkey, qkey, x, y, z, theta, scratch, raw):
    buf[p], buf[p + 1] = vkey, 27
    p = _f64(buf, p + 2, 0x09, x, scratch, raw)
    p = _f64(buf, p, 0x11, y, scratch, raw)
    p = _f64(buf, p, 0x19, z, scratch, raw)
    buf[p], buf[p + 1] = qkey, 36
    p = _f64(buf, p + 2, 0x09, 0.0, scratch, raw)
    p = _f64(buf, p, 0x11, 0.0, scratch, raw)
    p = _f64(buf, p, 0x19, math.sin(0.5 * theta), scratch, raw)
    return _f64(buf, p, 0x21, math.cos(0.5 * theta), scratch, raw)


@njit(cache=True)
def _pose(buf, p, key, x, y, z, theta, scratch, raw):
    buf[p], buf[p + 1] = key, 67
    return _vec_quat(buf, p + 2, 0x0A, 0x12, x, y, z, theta, scratch, raw)


@njit(cache=True)
def _colour(buf, p, key, k, scratch, raw):
    buf[p], buf[p + 1] = key, 36
    p += 2
    for i in range(4):
        p = _f64(buf, p, 0x09 + 8 * i, _COLOURS[k, i], scratch, raw)
    return p


@njit(cache=True)
def _points(buf, p, key, xyz, scratch, raw):
    """Repeated ``Point3`` (29 bytes each) from C-contiguous little-endian ``xyz`` (n, 3)."""
    src = xyz.reshape(-1).view(np.uint8)
    for i in range(xyz.shape[0]):
        o, r = p + 29 * i, 24 * i
        buf[o], buf[o + 1] = key, 27
        for c in range(3):
            buf[o + 2 + 9 * c] = 0x09 + 8 * c
            for b in range(8):
                buf[o + 3 + 9 * c + b] = src[r + 8 * c + b]
    return p + 29 * xyz.shape[0]


@njit(cache=True)
def _line(buf, p, kind, xyz, colour, thickness, scratch, raw):
    """A ``SceneEntity.lines`` field (key 0x5A) holding one ``LinePrimitive``."""
    s = _open(buf, p, 0x5A)
    buf[s], buf[s + 1] = 0x08, kind
    q = _pose(buf, s + 2, 0x12, 0.0, 0.0, 0.0, 0.0, scratch, raw)
    q = _f64(buf, q, 0x19, thickness, scratch, raw)
    q = _points(buf, q, 0x2A, xyz, scratch, raw)
    q = _colour(buf, q, 0x32, colour, scratch, raw)
    return _close(buf, s, q)


@njit(cache=True)
def _triangles(buf, p, xyz, indices, colour, scratch, raw):
    """A ``SceneEntity.triangles`` field (key 0x62): one ``TriangleListPrimitive``."""
    s = _open(buf, p, 0x62)
    q = _pose(buf, s, 0x0A, 0.0, 0.0, 0.0, 0.0, scratch, raw)
    q = _points(buf, q, 0x12, xyz, scratch, raw)
    q = _colour(buf, q, 0x1A, colour, scratch, raw)
    t = _open(buf, q, 0x2A)
    for i in range(indices.shape[0]):
        v = indices[i]
        for b in range(4):
            buf[t + 4 * i + b] = (v >> (8 * b)) & 0xFF
    q = _close(buf, t, t + 4 * indices.shape[0])
    return _close(buf, s, q)


@njit(cache=True)
def _entity_start(buf, p, sec, nanos, frame, name):
    """Open ``SceneUpdate.entities`` (key 0x12), write stamp, frame and id; returns the
    content start and the write position."""
    s = _open(buf, p, 0x12)
    q = _stamp(buf, s, sec, nanos)
    q = _text(buf, q, 0x12, frame)
    return s, _text(buf, q, 0x1A, name)


@njit(cache=True)
def _pose_in_frame(buf, p, sec, nanos, pose, scratch, raw):
    p = _stamp(buf, p, sec, nanos)
    p = _text(buf, p, 0x12, _MAP)
    return _pose(buf, p, 0x1A, pose[0], pose[1], 0.0, pose[2], scratch, raw)


@njit(cache=True)
def _transform(buf, p, sec, nanos, parent, child, x, y, theta, scratch, raw):
    s = _open(buf, p, 0x0A)
    q = _stamp(buf, s, sec, nanos)
    q = _text(buf, q, 0x12, parent)
    q = _text(buf, q, 0x1A, child)
    q = _vec_quat(buf, q, 0x22, 0x2A, x, y, 0.0, theta, scratch, raw)
    return _close(buf, s, q)


@njit(cache=True)
def _laser_scan(buf, p, sec, nanos, ranges, lo, hi, angle_min, angle_max, scratch, raw):
    p = _stamp(buf, p, sec, nanos)
    p = _text(buf, p, 0x12, _LASER)
    p = _pose(buf, p, 0x1A, 0.0, 0.0, 0.0, 0.0, scratch, raw)
    p = _f64(buf, p, 0x21, angle_min, scratch, raw)
    p = _f64(buf, p, 0x29, angle_max, scratch, raw)
    s = _open(buf, p, 0x32)
    out = ranges.copy()
    for i in range(out.shape[0]):
        r = out[i]
        if not (math.isfinite(r) and r > 0.0 and r >= lo and r <= hi):
            out[i] = np.nan
    n = 8 * out.shape[0]
    buf[s:s + n] = out.view(np.uint8)
    return _close(buf, s, s + n)


@njit(cache=True)
def scan_messages(sec, nanos, pose, odom, has_odom, align, has_align, truth, has_truth, offset,
                  z, cov, has_detail, ranges, range_min, range_max, angle_min, angle_max, start,
                  end, rho, alpha, lcov, samples, oi, mi, accepted, mstart, mend, ring_samples):
    """The bytes of one scan's eight messages and their ``(9,)`` boundaries.

    ``pose``, ``odom`` (odometry frame), ``align`` (``map -> odom`` of the first
    scan), ``truth`` and ``offset`` are ``(x, y, theta)``; ``cov`` the (3, 3) pose
    covariance; the scan's ``ranges`` (invalid beams written NaN); the observed
    lines (sensor frame) and the matched pairs ``oi, mi, accepted`` into the map
    faces ``mstart, mend``.  Message ``i`` is ``buf[offsets[i]:offsets[i + 1]]``
    (empty for ``/odometry`` without ``has_odom`` and ``has_align``, ``/truth``
    without ``has_truth``, and ``/scan``, ``/lines``, ``/matches`` without
    ``has_detail``).
    """
    k, m = rho.shape[0], oi.shape[0]
    vertices, indices = band_mesh(rho, alpha, lcov, start, end, samples, 2.0)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    laser = np.array([pose[0] + c * offset[0] - s * offset[1],
                      pose[1] + s * offset[0] + c * offset[1], pose[2] + offset[2]])
    good = match_segments(start, end, oi, mi, accepted, True, mstart, mend, laser, z)
    bad = match_segments(start, end, oi, mi, accepted, False, mstart, mend, laser, z)
    ring = ellipse_ring(cov[0, 0], cov[0, 1], cov[1, 1], pose[0], pose[1], 0.0, 2.0,
                        ring_samples)
    wedge = heading_wedge(pose[0], pose[1], pose[2], 2.0 * math.sqrt(max(cov[2, 2], 0.0)), 0.5)
    seg = np.zeros((2 * k, 3))
    for i in range(k):
        seg[2 * i, 0], seg[2 * i, 1] = start[i, 0], start[i, 1]
        seg[2 * i + 1, 0], seg[2 * i + 1, 1] = end[i, 0], end[i, 1]
    points = seg.shape[0] + vertices.shape[0] + good.shape[0] + bad.shape[0] + ring_samples + 4
    buf = np.empty(4096 + 8 * ranges.shape[0] + 29 * points + 4 * indices.shape[0], np.uint8)
    scratch = np.empty(1, np.float64)
    raw = scratch.view(np.uint8)
    offsets = np.zeros(9, np.int64)
    # /tf: map -> odom (estimate (+) odometry^-1), odom -> base_link (the odometry)
    o = odom if has_odom else pose
    co, so = math.cos(o[2]), math.sin(o[2])
    ix, iy = -co * o[0] - so * o[1], so * o[0] - co * o[1]          # odometry^-1
    cx, cy = pose[0] + c * ix - s * iy, pose[1] + s * ix + c * iy
    cth = pose[2] - o[2]
    if not has_odom:
        cx, cy, cth = 0.0, 0.0, 0.0
    p = _transform(buf, 0, sec, nanos, _MAP, _ODOM, cx, cy, cth, scratch, raw)
    p = _transform(buf, p, sec, nanos, _ODOM, _BASE, o[0], o[1], o[2], scratch, raw)
    offsets[1] = p
    p = _pose_in_frame(buf, p, sec, nanos, pose, scratch, raw)
    offsets[2] = p
    if has_odom and has_align:
        ca, sa = math.cos(align[2]), math.sin(align[2])
        mo = np.array([align[0] + ca * odom[0] - sa * odom[1],
                       align[1] + sa * odom[0] + ca * odom[1], align[2] + odom[2]])
        p = _pose_in_frame(buf, p, sec, nanos, mo, scratch, raw)
    offsets[3] = p
    if has_truth:
        p = _pose_in_frame(buf, p, sec, nanos, truth, scratch, raw)
    offsets[4] = p
    if has_detail:
        p = _laser_scan(buf, p, sec, nanos, ranges, range_min, range_max, angle_min, angle_max,
                        scratch, raw)
    offsets[5] = p
    if has_detail:
        e, q = _entity_start(buf, p, sec, nanos, _LASER, _LINES)
        if k:
            q = _line(buf, q, 2, seg, 0, 0.03, scratch, raw)
            q = _triangles(buf, q, vertices, indices, 1, scratch, raw)
        p = _close(buf, e, q)
    offsets[6] = p
    if has_detail:
        e, q = _entity_start(buf, p, sec, nanos, _MAP, _MATCHES)
        if good.shape[0]:
            q = _line(buf, q, 2, good, 2, 0.06, scratch, raw)
        if bad.shape[0]:
            q = _line(buf, q, 2, bad, 3, 0.06, scratch, raw)
        p = _close(buf, e, q)
    offsets[7] = p
    e, q = _entity_start(buf, p, sec, nanos, _MAP, _COVARIANCE)
    q = _line(buf, q, 0, ring, 4, 0.02, scratch, raw)
    q = _line(buf, q, 2, wedge, 4, 0.02, scratch, raw)
    offsets[8] = _close(buf, e, q)
    return buf, offsets


# -- MCAP framing -------------------------------------------------------------------------

#: Bytes of a Message record before its data.
RECORD_HEADER = 31


@njit(cache=True)
def _u64(chunk, p, v):
    for i in range(8):
        chunk[p + i] = (v >> (8 * i)) & 0xFF


@njit(cache=True)
def _put(chunk, size, cid, log_time, data, a, b, index, n):
    chunk[size] = 0x05
    _u64(chunk, size + 1, 22 + b - a)
    chunk[size + 9] = cid & 0xFF
    chunk[size + 10] = (cid >> 8) & 0xFF
    chunk[size + 11:size + 15] = 0
    _u64(chunk, size + 15, log_time)
    _u64(chunk, size + 23, log_time)
    chunk[size + 31:size + 31 + b - a] = data[a:b]
    index[n, 0], index[n, 1], index[n, 2] = cid, log_time, size
    return size + 31 + b - a


@njit(cache=True)
def frame_messages(chunk, size, index, n, log_time, channel_ids, data, bounds, keep_empty,
                   extra, extra_channel):
    """Append message records to ``chunk`` from ``size``; returns ``(size, n)`` after them.

    Message ``i`` (channel ``channel_ids[i]``) is ``data[bounds[i]:bounds[i + 1]]``
    (``uint8``), skipped when empty unless ``keep_empty``; then ``extra`` on
    ``extra_channel`` when ``extra_channel > 0``.  Row ``n`` on of ``index``
    (``(N, 3)`` int64) gets ``(channel, log_time, record offset)`` per message.
    The caller makes room: ``chunk`` holds ``size + len(data) + len(extra) +
    31 (len(channel_ids) + 1)`` bytes, ``index`` ``n + len(channel_ids) + 1`` rows.
    """
    for i in range(channel_ids.shape[0]):
        a, b = bounds[i], bounds[i + 1]
        if b > a or keep_empty:
            size = _put(chunk, size, channel_ids[i], log_time, data, a, b, index, n)
            n += 1
    if extra_channel > 0:
        size = _put(chunk, size, extra_channel, log_time, extra, 0, extra.shape[0], index, n)
        n += 1
    return size, n
