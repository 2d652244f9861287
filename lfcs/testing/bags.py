"""Small ROS 2 bags with chosen LaserScan fields, for the bad-input tests (rosbags writer)."""

from __future__ import annotations

__all__ = ["scan_bag"]

import numpy as np

SCAN = "sensor_msgs/msg/LaserScan"


def scan_bag(path, scans, *, storage="sqlite3"):
    """A ROS 2 bag with one ``/scan`` message per dict of ``scans`` (LaserScan field overrides).

    Each dict may set ``ranges`` (list), ``angle_min``, ``angle_increment``,
    ``range_min``, ``range_max`` and ``time_increment``; ``sec`` is the stamp.
    """
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        conn = writer.add_connection("/scan", SCAN, typestore=ts)
        for i, fields in enumerate(scans):
            header = T["std_msgs/msg/Header"](
                stamp=T["builtin_interfaces/msg/Time"](sec=1 + i, nanosec=0), frame_id="laser")
            ranges = np.asarray(fields.get("ranges", [2.0] * 181), dtype=np.float32)
            msg = T[SCAN](header=header, angle_min=fields.get("angle_min", -np.pi / 2),
                          angle_max=np.pi / 2,
                          angle_increment=fields.get("angle_increment", np.pi / 180),
                          time_increment=fields.get("time_increment", 0.0), scan_time=0.1,
                          range_min=fields.get("range_min", 0.1),
                          range_max=fields.get("range_max", 30.0), ranges=ranges,
                          intensities=np.zeros(0, dtype=np.float32))
            writer.write(conn, (1 + i) * 1_000_000_000, ts.serialize_cdr(msg, SCAN))
    return path
