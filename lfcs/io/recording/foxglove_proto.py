"""Foxglove messages encoded straight to protobuf bytes (vectorised, no message objects).

The recordings of :mod:`lfcs.io.recording.mcap_writer` hold eight messages per scan;
building them as protobuf objects costs more than the localization itself,
so they are written here from the wire format: a field is its key (field
number and wire type) and its value -- a varint, 8 little-endian bytes of a
double, or a length and the bytes of a sub-message.  Repeated points are one
numpy array written at once.  The bytes decode with the classes of
``foxglove-schemas-protobuf`` (the tests check every message that way); the
field numbers are those of the Foxglove schemas (``foxglove.LaserScan``,
``PoseInFrame``, ``PosesInFrame``, ``FrameTransforms``, ``SceneUpdate``).

Every function returns the bytes of a message (not of a field) unless its
name says ``field``; ``stamp`` is the bytes of a ``google.protobuf.Timestamp``
(:func:`timestamp`, encoded once per scan).  Lengths in metres, angles in
radians, times in seconds.  Points are passed encoded: :func:`points_field`
here.  The per-scan messages of a recording are written by the compiled
:func:`lfcs.kernels.recording.scan_messages`; these functions are its reference
(the tests compare the bytes) and write the once-only messages.
"""

from __future__ import annotations

import functools
import math
import struct

import numpy as np

__all__ = ["split_time", "timestamp", "pose", "color", "points_field", "laser_scan",
           "pose_in_frame", "poses_in_frame", "frame_transforms", "line_primitive",
           "triangle_primitive", "scene_entity", "scene_update", "LINE_STRIP", "LINE_LOOP",
           "LINE_LIST"]

#: ``foxglove.LinePrimitive.Type`` values.
LINE_STRIP, LINE_LOOP, LINE_LIST = 0, 1, 2

_F64 = struct.Struct("<d")
# Vector3 / Point3 (x, y, z) and Quaternion (x, y, z, w): keys 0x09, 0x11, 0x19, 0x21
_VEC3 = struct.Struct("<BdBdBd")
_QUAT = struct.Struct("<BdBdBdBd")


def _varint(value: int) -> bytes:
    """Base-128 varint of a non-negative int (negative: 64-bit two's complement)."""
    if 0 <= value < 0x80:
        return _SMALL[value]
    if 0 < value < 0x4000:
        return bytes(((value & 0x7F) | 0x80, value >> 7))
    value &= 0xFFFFFFFFFFFFFFFF
    out = bytearray()
    while value >= 0x80:
        out.append((value & 0x7F) | 0x80)
        value >>= 7
    out.append(value)
    return bytes(out)


_SMALL = [bytes((i,)) for i in range(0x80)]


def _len_field(key: bytes, payload: bytes) -> bytes:
    """A length-delimited field (sub-message, string, packed array); ``key`` its key byte."""
    n = len(payload)
    if n < 0x80:
        return key + _SMALL[n] + payload
    if n < 0x4000:
        return key + bytes(((n & 0x7F) | 0x80, n >> 7)) + payload
    return key + _varint(n) + payload


@functools.lru_cache(maxsize=256)
def _str(text: str) -> bytes:
    """Length and UTF-8 bytes of a string field's value (frame and entity names repeat)."""
    data = text.encode("utf-8")
    return _varint(len(data)) + data


def split_time(t: float) -> tuple[int, int]:
    """``(seconds, nanoseconds)`` of ``t`` seconds, nanoseconds in ``[0, 1e9)`` (rounded)."""
    sec = math.floor(t)
    nanos = round((t - sec) * 1e9)
    if nanos >= 1_000_000_000:
        sec, nanos = sec + 1, nanos - 1_000_000_000
    return sec, nanos


def timestamp(sec: int, nanos: int) -> bytes:
    """``google.protobuf.Timestamp`` (seconds, nanoseconds) as the field 1 of a message."""
    body = (b"\x08" + _varint(sec) if sec else b"") + (b"\x10" + _varint(nanos) if nanos else b"")
    return _len_field(b"\x0a", body)


def pose(x: float, y: float, z: float, theta: float) -> bytes:
    """``foxglove.Pose`` at ``(x, y, z)`` turned ``theta`` about z."""
    half = 0.5 * theta
    return (b"\x0a\x1b" + _VEC3.pack(0x09, x, 0x11, y, 0x19, z) + b"\x12\x24"
            + _QUAT.pack(0x09, 0.0, 0x11, 0.0, 0x19, math.sin(half), 0x21, math.cos(half)))


_IDENTITY = pose(0.0, 0.0, 0.0, 0.0)
_IDENTITY_FIELD = {key: _len_field(key, _IDENTITY) for key in (b"\x0a", b"\x12", b"\x1a")}


def color(r: float, g: float, b: float, a: float = 1.0) -> bytes:
    """``foxglove.Color`` (components in [0, 1])."""
    return _QUAT.pack(0x09, r, 0x11, g, 0x19, b, 0x21, a)


def points_field(field: int, xyz: np.ndarray) -> bytes:
    """Repeated ``foxglove.Point3`` field from an (n, 3) array (numpy; the reference)."""
    xyz = np.ascontiguousarray(xyz, dtype="<f8").reshape(-1, 3)
    n = xyz.shape[0]
    buf = np.empty((n, 29), np.uint8)
    buf[:, 0] = (field << 3) | 2
    buf[:, 1] = 27
    buf[:, 2], buf[:, 11], buf[:, 20] = 0x09, 0x11, 0x19
    raw = xyz.view(np.uint8).reshape(n, 24)
    buf[:, 3:11], buf[:, 12:20], buf[:, 21:29] = raw[:, 0:8], raw[:, 8:16], raw[:, 16:24]
    return buf.tobytes()


def laser_scan(stamp: bytes, frame: str, start_angle: float, end_angle: float,
               ranges: np.ndarray) -> bytes:
    """``foxglove.LaserScan`` in ``frame`` (at its origin); ranges in metres, shape (n,)."""
    data = np.ascontiguousarray(ranges, dtype="<f8").tobytes()
    return (stamp + b"\x12" + _str(frame) + _IDENTITY_FIELD[b"\x1a"]
            + _DOUBLE_KEYS[4] + _F64.pack(start_angle) + _DOUBLE_KEYS[5] + _F64.pack(end_angle)
            + _len_field(b"\x32", data))


_DOUBLE_KEYS = {f: bytes(((f << 3) | 1,)) for f in range(1, 8)}


def pose_in_frame(stamp: bytes, frame: str, pose_bytes: bytes) -> bytes:
    """``foxglove.PoseInFrame`` (``pose_bytes`` from :func:`pose`)."""
    return stamp + b"\x12" + _str(frame) + _len_field(b"\x1a", pose_bytes)


def poses_in_frame(stamp: bytes, frame: str, poses: np.ndarray, z: float = 0.0) -> bytes:
    """``foxglove.PosesInFrame`` of ``poses`` (n, 3) ``x, y, theta``."""
    body = b"".join(_len_field(b"\x1a", pose(float(x), float(y), z, float(th)))
                    for x, y, th in poses)
    return stamp + b"\x12" + _str(frame) + body


def frame_transforms(stamp: bytes, transforms) -> bytes:
    """``foxglove.FrameTransforms`` of ``(parent, child, x, y, z, theta)`` tuples."""
    out = []
    for parent, child, x, y, z, theta in transforms:
        half = 0.5 * theta
        body = (stamp + _frames_head(parent, child) + b"\x22\x1b" + _VEC3.pack(0x09, x, 0x11, y, 0x19, z) + b"\x2a\x24"
                + _QUAT.pack(0x09, 0.0, 0x11, 0.0, 0x19, math.sin(half), 0x21, math.cos(half)))
        out.append(_len_field(b"\x0a", body))
    return b"".join(out)


@functools.lru_cache(maxsize=64)
def _frames_head(parent: str, child: str) -> bytes:
    return b"\x12" + _str(parent) + b"\x1a" + _str(child)


def line_primitive(kind: int, points: bytes, rgba: bytes, thickness: float,
                   scale_invariant: bool = False) -> bytes:
    """``foxglove.LinePrimitive`` through ``points`` (the field 5 bytes from
    :func:`points_field`), one colour (:func:`color`)."""
    return _line_head(kind, thickness, scale_invariant) + points + b"\x32\x24" + rgba


@functools.lru_cache(maxsize=64)
def _line_head(kind: int, thickness: float, scale_invariant: bool) -> bytes:
    return (_SMALL[8] + _SMALL[kind] + _IDENTITY_FIELD[b"\x12"] + _DOUBLE_KEYS[3]
            + _F64.pack(thickness) + (b"\x20\x01" if scale_invariant else b""))


def triangle_primitive(points: bytes, rgba: bytes, indices=None) -> bytes:
    """``foxglove.TriangleListPrimitive``: every 3 ``points`` (the field 2 bytes from
    :func:`points_field`) a triangle, or every 3 ``indices`` (uint32) when given."""
    tail = b"" if indices is None else _len_field(
        b"\x2a", np.ascontiguousarray(indices, dtype="<u4").tobytes())
    return _IDENTITY_FIELD[b"\x0a"] + points + b"\x1a\x24" + rgba + tail


def scene_entity(stamp: bytes, frame: str, entity_id: str, lines=(), triangles=()) -> bytes:
    """``foxglove.SceneEntity`` with line and triangle primitives (bytes of each)."""
    parts = [stamp, _entity_head(frame, entity_id)]
    parts.extend(_len_field(b"\x5a", p) for p in lines)
    parts.extend(_len_field(b"\x62", p) for p in triangles)
    return b"".join(parts)


@functools.lru_cache(maxsize=64)
def _entity_head(frame: str, entity_id: str) -> bytes:
    return b"\x12" + _str(frame) + b"\x1a" + _str(entity_id)


def scene_update(entities) -> bytes:
    """``foxglove.SceneUpdate`` of entities (bytes of each, :func:`scene_entity`)."""
    return b"".join(_len_field(b"\x12", e) for e in entities)
