"""Foxglove messages encoded straight to protobuf bytes (vectorised, no message objects).

The recordings of :mod:`lfcs.io.mcap_writer` hold tens of messages per scan;
building them as protobuf objects costs more than the localization itself,
so they are written here from the wire format: a field is its key (field
number and wire type) and its value -- a varint, 8 little-endian bytes of a
double, or a length and the bytes of a sub-message.  Repeated points are one
numpy array written at once.  The bytes decode with the classes of
``foxglove-schemas-protobuf`` (the tests check every message that way); the
field numbers are those of the Foxglove schemas (``foxglove.LaserScan``,
``PoseInFrame``, ``PosesInFrame``, ``FrameTransforms``, ``SceneUpdate``).

Every function returns the bytes of a message (not of a field) unless its
name says ``field``.  Lengths in metres, angles in radians, times in seconds.
"""

from __future__ import annotations

import math
import struct

import numpy as np

__all__ = ["split_time", "timestamp", "pose", "identity_pose", "color", "laser_scan", "pose_in_frame",
           "poses_in_frame", "frame_transforms", "line_primitive", "triangle_primitive",
           "scene_entity", "scene_update", "LINE_STRIP", "LINE_LOOP", "LINE_LIST"]

#: ``foxglove.LinePrimitive.Type`` values.
LINE_STRIP, LINE_LOOP, LINE_LIST = 0, 1, 2

_F64 = struct.Struct("<d")
# Vector3 / Point3 (x, y, z) and Quaternion (x, y, z, w): keys 0x09, 0x11, 0x19, 0x21
_VEC3 = struct.Struct("<BdBdBd")
_QUAT = struct.Struct("<BdBdBdBd")


def _varint(value: int) -> bytes:
    """Base-128 varint of a non-negative int (negative: 64-bit two's complement)."""
    value &= 0xFFFFFFFFFFFFFFFF
    if value < 0x80:
        return bytes((value,))
    out = bytearray()
    while value >= 0x80:
        out.append((value & 0x7F) | 0x80)
        value >>= 7
    out.append(value)
    return bytes(out)


def _key(field: int, wire: int) -> bytes:
    return _varint((field << 3) | wire)


def _len_field(field: int, payload: bytes) -> bytes:
    """A length-delimited field (sub-message, string, packed array)."""
    return _key(field, 2) + _varint(len(payload)) + payload


def _double_field(field: int, value: float) -> bytes:
    return _key(field, 1) + _F64.pack(value)


def _string_field(field: int, text: str) -> bytes:
    return _len_field(field, text.encode("utf-8"))


def split_time(t: float) -> tuple[int, int]:
    """``(seconds, nanoseconds)`` of ``t`` seconds, nanoseconds in ``[0, 1e9)`` (rounded)."""
    sec = math.floor(t)
    nanos = round((t - sec) * 1e9)
    if nanos >= 1_000_000_000:
        sec, nanos = sec + 1, nanos - 1_000_000_000
    return sec, nanos


def timestamp(t: float) -> bytes:
    """``google.protobuf.Timestamp`` of ``t`` seconds (nanoseconds rounded)."""
    sec, nanos = split_time(t)
    return (b"\x08" + _varint(sec) if sec else b"") + (b"\x10" + _varint(nanos) if nanos else b"")


def pose(x: float, y: float, z: float, theta: float) -> bytes:
    """``foxglove.Pose`` at ``(x, y, z)`` turned ``theta`` about z."""
    half = 0.5 * theta
    return (b"\x0a\x1b" + _VEC3.pack(0x09, x, 0x11, y, 0x19, z) + b"\x12\x24"
            + _QUAT.pack(0x09, 0.0, 0x11, 0.0, 0x19, math.sin(half), 0x21, math.cos(half)))


def identity_pose() -> bytes:
    """``foxglove.Pose`` of the identity (unit quaternion)."""
    return _IDENTITY


_IDENTITY = pose(0.0, 0.0, 0.0, 0.0)


def color(r: float, g: float, b: float, a: float = 1.0) -> bytes:
    """``foxglove.Color`` (components in [0, 1])."""
    return _QUAT.pack(0x09, r, 0x11, g, 0x19, b, 0x21, a)


def _points_field(field: int, xyz: np.ndarray) -> bytes:
    """Repeated ``foxglove.Point3`` field from an (n, 3) array, in one numpy pass."""
    xyz = np.ascontiguousarray(xyz, dtype="<f8").reshape(-1, 3)
    n = xyz.shape[0]
    buf = np.empty((n, 29), np.uint8)
    buf[:, 0] = (field << 3) | 2
    buf[:, 1] = 27
    buf[:, 2], buf[:, 11], buf[:, 20] = 0x09, 0x11, 0x19
    raw = xyz.view(np.uint8).reshape(n, 24)
    buf[:, 3:11], buf[:, 12:20], buf[:, 21:29] = raw[:, 0:8], raw[:, 8:16], raw[:, 16:24]
    return buf.tobytes()


def laser_scan(t: float, frame: str, start_angle: float, end_angle: float,
               ranges: np.ndarray) -> bytes:
    """``foxglove.LaserScan`` in ``frame`` (at its origin); ranges in metres, shape (n,)."""
    data = np.ascontiguousarray(ranges, dtype="<f8").tobytes()
    return (_len_field(1, timestamp(t)) + _string_field(2, frame) + _len_field(3, _IDENTITY)
            + _double_field(4, start_angle) + _double_field(5, end_angle) + _len_field(6, data))


def pose_in_frame(t: float, frame: str, pose_bytes: bytes) -> bytes:
    """``foxglove.PoseInFrame`` (``pose_bytes`` from :func:`pose`)."""
    return _len_field(1, timestamp(t)) + _string_field(2, frame) + _len_field(3, pose_bytes)


def poses_in_frame(t: float, frame: str, poses: np.ndarray, z: float = 0.0) -> bytes:
    """``foxglove.PosesInFrame`` of ``poses`` (n, 3) ``x, y, theta``."""
    body = b"".join(_len_field(3, pose(float(x), float(y), z, float(th))) for x, y, th in poses)
    return _len_field(1, timestamp(t)) + _string_field(2, frame) + body


def frame_transforms(t: float, transforms) -> bytes:
    """``foxglove.FrameTransforms`` of ``(parent, child, x, y, z, theta)`` tuples."""
    stamp = _len_field(1, timestamp(t))
    out = []
    for parent, child, x, y, z, theta in transforms:
        half = 0.5 * theta
        body = (stamp + _string_field(2, parent) + _string_field(3, child)
                + b"\x22\x1b" + _VEC3.pack(0x09, x, 0x11, y, 0x19, z) + b"\x2a\x24"
                + _QUAT.pack(0x09, 0.0, 0x11, 0.0, 0x19, math.sin(half), 0x21, math.cos(half)))
        out.append(_len_field(1, body))
    return b"".join(out)


def line_primitive(kind: int, points: np.ndarray, rgba: bytes, thickness: float,
                   scale_invariant: bool = False) -> bytes:
    """``foxglove.LinePrimitive`` through ``points`` (n, 3), one colour (:func:`color`)."""
    return (b"\x08" + _varint(kind) + _len_field(2, _IDENTITY) + _double_field(3, thickness)
            + (b"\x20\x01" if scale_invariant else b"") + _points_field(5, points)
            + _len_field(6, rgba))


def triangle_primitive(points: np.ndarray, rgba: bytes) -> bytes:
    """``foxglove.TriangleListPrimitive``: every 3 rows of ``points`` (3m, 3) a triangle."""
    return _len_field(1, _IDENTITY) + _points_field(2, points) + _len_field(3, rgba)


def scene_entity(t: float, frame: str, entity_id: str, lines=(), triangles=()) -> bytes:
    """``foxglove.SceneEntity`` with line and triangle primitives (bytes of each)."""
    return (_len_field(1, timestamp(t)) + _string_field(2, frame) + _string_field(3, entity_id)
            + b"".join(_len_field(11, p) for p in lines)
            + b"".join(_len_field(12, p) for p in triangles))


def scene_update(entities) -> bytes:
    """``foxglove.SceneUpdate`` of entities (bytes of each, :func:`scene_entity`)."""
    return b"".join(_len_field(2, e) for e in entities)
