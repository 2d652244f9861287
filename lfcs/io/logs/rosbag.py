"""ROS 1 and ROS 2 bags through the ``rosbags`` library, streamed.

``sensor_msgs/LaserScan`` messages become :class:`~lfcs.scans.scan.ScanEvent` and
``nav_msgs/Odometry`` messages :class:`~lfcs.scans.scan.OdometryEvent` (position
x, y and the yaw of the orientation quaternion; twist ``(linear.x,
angular.z)``).  Events come in the bag's time order, timestamped with the
message header's stamp (the bag's receive time when the header stamp is
zero).  Topics are chosen by name or, by default, by message type: the only
topic of that type, or ``/scan`` / ``/odom`` among several.

A ROS 1 bag is a ``.bag`` file; a ROS 2 bag is its directory (with
``metadata.yaml``) or its ``.db3`` / ``.mcap`` storage file.  An unreadable,
truncated or unrecognised bag is an :class:`~lfcs.errors.InputError`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Iterator

import numpy as np
from pydantic import Field

from lfcs.errors import InputError
from lfcs.geometry import wrap_angle
from lfcs.models import StrictModel
from lfcs.scans.scan import LaserScan, LogEvent, OdometryEvent, OnBackwards, ScanEvent, TimeOrder

__all__ = ["SCAN_TYPE", "ODOM_TYPE", "quaternion_yaw", "read_bag", "bag_topics", "bag_scan_count",
           "is_ros2_bag_dir", "BagReaderParams", "BagReader", "scan_event", "odom_event"]

SCAN_TYPE = "sensor_msgs/msg/LaserScan"
ODOM_TYPE = "nav_msgs/msg/Odometry"
_DEFAULT_TOPIC = {SCAN_TYPE: "/scan", ODOM_TYPE: "/odom"}


def quaternion_yaw(x, y, z, w):
    """Yaw (rotation about z, radians in ``[-pi, pi)``) of unit quaternions.

    Parameters
    ----------
    x, y, z, w : float or array_like
        Quaternion components (any common shape).
    """
    x, y, z, w = (np.asarray(v, float) for v in (x, y, z, w))
    return wrap_angle(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


def _bag_paths(path: Path) -> Path:
    """The path ``AnyReader`` wants (a ROS 2 storage file means its directory)."""
    if not path.exists():
        raise InputError(path, "no such file or directory")
    if path.is_dir():
        if not (path / "metadata.yaml").exists():
            raise InputError(path, "directory is not a ROS 2 bag (no metadata.yaml)")
        return path
    if path.name == "metadata.yaml" or (
            path.suffix.lower() in (".db3", ".mcap") and (path.parent / "metadata.yaml").exists()):
        return path.parent
    return path


def is_ros2_bag_dir(path) -> bool:
    """True for a directory holding a ROS 2 bag (``metadata.yaml``)."""
    path = Path(path)
    return path.is_dir() and (path / "metadata.yaml").is_file()


def _open_reader(path: Path):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    target = _bag_paths(path)
    reader = AnyReader([target], default_typestore=get_typestore(Stores.LATEST))
    try:
        reader.open()
    except Exception as exc:  # rosbags raises several types for bad bags
        raise InputError(path, f"not a readable ROS bag: {' '.join(str(exc).split())}") from None
    return reader


def bag_topics(path) -> dict[str, str]:
    """Topic -> message type of every connection in a bag."""
    path = Path(path)
    reader = _open_reader(path)
    try:
        return {c.topic: c.msgtype for c in reader.connections}
    finally:
        reader.close()


def bag_scan_count(path) -> int:
    """How many ``sensor_msgs/msg/LaserScan`` messages a bag's index holds (all topics)."""
    path = Path(path)
    reader = _open_reader(path)
    try:
        return sum(c.msgcount for c in reader.connections if c.msgtype == SCAN_TYPE)
    finally:
        reader.close()


def _pick_topic(path, connections, msgtype: str, wanted: str | None, required: bool):
    """The connections of the selected topic of ``msgtype`` (list, maybe empty)."""
    topics = sorted({c.topic for c in connections if c.msgtype == msgtype})
    if wanted is None:
        if len(topics) == 1:
            wanted = topics[0]
        elif _DEFAULT_TOPIC[msgtype] in topics:
            wanted = _DEFAULT_TOPIC[msgtype]
        elif topics:
            raise InputError(path, f"several {msgtype} topics ({', '.join(topics)}): "
                                   "choose one with the topic parameter")
        elif required:
            raise InputError(path, f"no {msgtype} topic in the bag")
        else:
            return []
    picked = [c for c in connections if c.topic == wanted]
    if not picked:
        listed = ", ".join(topics) or "none"
        raise InputError(path, f"no topic {wanted!r} in the bag ({msgtype} topics: {listed})")
    if picked[0].msgtype != msgtype:
        raise InputError(path, f"topic {wanted!r} has type {picked[0].msgtype}, not {msgtype}")
    return picked


def _stamp(msg, bag_ns: int) -> float:
    stamp = msg.header.stamp
    if stamp.sec == 0 and stamp.nanosec == 0:
        return bag_ns * 1e-9
    return stamp.sec + stamp.nanosec * 1e-9


def _scan_problem(msg, t: float) -> str | None:
    """Why a LaserScan message cannot be used (non-finite geometry, no beams), or ``None``."""
    fields = {"header.stamp": t, "angle_min": float(msg.angle_min),
              "angle_increment": float(msg.angle_increment), "range_min": float(msg.range_min),
              "time_increment": float(msg.time_increment)}
    bad = [name for name, value in fields.items() if not math.isfinite(value)]
    if bad:
        return f"non-finite {', '.join(bad)}"
    if math.isnan(float(msg.range_max)):
        return "range_max is NaN"
    if len(msg.ranges) == 0:
        return "a scan with 0 beams"
    if fields["angle_increment"] == 0 and len(msg.ranges) > 1:
        return "angle_increment is 0"
    return None


def scan_event(msg, t: float, path=None, count: int = 0) -> ScanEvent:
    problem = _scan_problem(msg, t)
    if problem is not None:
        raise InputError(path, f"message {count}: {problem}")
    ranges = np.asarray(msg.ranges, dtype=float)
    range_max = float(msg.range_max) if msg.range_max > 0 else math.inf
    scan = LaserScan(ranges, float(msg.angle_min), float(msg.angle_increment),
                     float(max(msg.range_min, 0.0)), range_max, t, float(msg.time_increment))
    return ScanEvent(t, scan)


def odom_event(msg, t: float, path=None, count: int = 0) -> OdometryEvent:
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    values = (t, p.x, p.y, q.x, q.y, q.z, q.w, msg.twist.twist.linear.x, msg.twist.twist.angular.z)
    if not all(math.isfinite(float(v)) for v in values):
        raise InputError(path, f"message {count}: non-finite odometry (NaN or infinity)")
    yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    yaw = wrap_angle(yaw) if yaw >= math.pi else yaw  # atan2 may return +pi
    tw = msg.twist.twist
    twist = (float(tw.linear.x), float(tw.angular.z))
    return OdometryEvent(t, (float(p.x), float(p.y), yaw), twist)


def read_bag(path, scan_topic: str | None = None, odom_topic: str | None = None, *,
             on_backwards: str = "error", order: TimeOrder | None = None) -> Iterator[LogEvent]:
    """Stream scans and odometry from a ROS 1 or ROS 2 bag.

    Parameters
    ----------
    path : str or Path
        ``.bag`` file, ROS 2 bag directory, or its ``.db3`` / ``.mcap`` file.
    scan_topic, odom_topic : str, optional
        Topics to read (default: autodetected by message type).  A bag
        without odometry yields scans only.
    on_backwards : {"error", "skip", "pass"}
        Policy for a header stamp earlier than the previous event's (see
        :class:`lfcs.scans.scan.TimeOrder`).
    order : TimeOrder, optional
        Pass one to read the count of skipped events afterwards.

    Yields
    ------
    ScanEvent or OdometryEvent
        In bag time order.
    """
    path = Path(path)
    order = order or TimeOrder(path, on_backwards)
    reader = _open_reader(path)
    try:
        conns = reader.connections
        picked = (_pick_topic(path, conns, SCAN_TYPE, scan_topic, required=True)
                  + _pick_topic(path, conns, ODOM_TYPE, odom_topic, required=False))
        count = 0
        try:
            for conn, bag_ns, raw in reader.messages(connections=picked):
                count += 1
                msg = reader.deserialize(raw, conn.msgtype)
                t = _stamp(msg, bag_ns)
                if not order.accept(t, f"message {count} on {conn.topic}"):
                    continue
                make = scan_event if conn.msgtype == SCAN_TYPE else odom_event
                yield make(msg, t, path, count)
        except InputError:
            raise
        except Exception as exc:  # truncated chunk, bad CDR, ...
            raise InputError(path, f"message {count}: cannot read "
                                   f"({' '.join(str(exc).split()) or type(exc).__name__}); "
                                   "truncated or corrupt bag?") from None
    finally:
        reader.close()


class BagReaderParams(StrictModel):
    """Parameters of ``ros1-bag`` / ``ros2-bag``."""

    scan_topic: str | None = Field(None, description="sensor_msgs/LaserScan topic "
                                   "(default: the only one, or /scan)")
    odom_topic: str | None = Field(None, description="nav_msgs/Odometry topic "
                                   "(default: the only one, or /odom; none: scans only)")
    on_backwards: OnBackwards = "pass"


class BagReader:
    """Scans and odometry of a ROS 1 or ROS 2 bag (through ``rosbags``), a
    :class:`~lfcs.components.LogReader`; ``skipped``/``backwards`` count as in
    :class:`~lfcs.io.logs.jsonl_log.JsonlReader`."""

    def __init__(self, params: BagReaderParams):
        self.params = params
        self.skipped = self.backwards = 0

    def read(self, path):
        p = self.params
        order = TimeOrder(path, p.on_backwards)
        try:
            yield from read_bag(path, p.scan_topic, p.odom_topic, order=order)
        finally:
            self.skipped, self.backwards = order.skipped, order.backwards
