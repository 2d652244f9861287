"""lfcs values <-> ROS 2 messages: stamps, quaternions, covariances, scans, odometry, grids.

The readers' conversions are the bag reader's own (:func:`lfcs.io.logs.rosbag.scan_event`,
:func:`~lfcs.io.logs.rosbag.odom_event`), so a message read live gives the very event
``lfcs run`` reads from a bag.  Conventions (REP-103/105): metres, radians, yaw about
+z, the 6x6 covariances row-major over ``(x, y, z, rot x, rot y, rot z)``.
"""

from __future__ import annotations

import json
import math

import numpy as np

from lfcs.io.logs.rosbag import odom_event, quaternion_yaw, scan_event
from lfcs.io.ros2 import msgs

__all__ = ["to_time", "from_time", "yaw_quaternion", "yaw_of", "pose_msg", "covariance6",
           "covariance3", "scan_msg", "odom_msg", "transform", "tf_message", "grid_msg",
           "pose_stamped", "status_msg", "scan_event", "odom_event", "transform_pose"]

#: 3x3 (x, y, yaw) index -> index in the ROS 6x6 (x, y, z, roll, pitch, yaw)
_SIX = (0, 1, 5)


def to_time(t: float) -> msgs.Time:
    """``builtin_interfaces/Time`` of ``t`` seconds (``sec`` floored, ``nanosec`` in [0, 1e9)).

    ``from_time(to_time(t)) == t`` for the stamps of a log (a float whose
    ulp is coarser than a nanosecond rounds back to itself).
    """
    sec = math.floor(t)
    nanosec = int(round((t - sec) * 1e9))
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return msgs.Time(int(sec), nanosec)


def from_time(stamp) -> float:
    """Seconds of a ``builtin_interfaces/Time`` (as the bag reader computes them)."""
    return stamp.sec + stamp.nanosec * 1e-9


def yaw_quaternion(yaw: float, z: float = 0.0) -> msgs.Quaternion:
    """The unit quaternion of a rotation by ``yaw`` radians about +z."""
    return msgs.Quaternion(0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


def yaw_of(q) -> float:
    """Yaw, radians in [-pi, pi), of a quaternion message."""
    return float(quaternion_yaw(q.x, q.y, q.z, q.w))


def pose_msg(x: float, y: float, yaw: float, z: float = 0.0) -> msgs.Pose:
    return msgs.Pose(msgs.Point(float(x), float(y), float(z)), yaw_quaternion(yaw))


def covariance6(cov3) -> list:
    """Row-major 6x6 ``(x, y, z, rot x, rot y, rot z)`` of a 3x3 ``(x, y, yaw)`` covariance."""
    out = np.zeros((6, 6))
    out[np.ix_(_SIX, _SIX)] = np.asarray(cov3, float).reshape(3, 3)
    return out.reshape(36).tolist()


def covariance3(cov36) -> np.ndarray:
    """The 3x3 ``(x, y, yaw)`` block of a row-major 6x6 covariance, shape (3, 3)."""
    return np.asarray(cov36, float).reshape(6, 6)[np.ix_(_SIX, _SIX)].copy()


def _header(t: float, frame: str) -> msgs.Header:
    return msgs.Header(to_time(t), frame)


def scan_msg(scan, t: float, frame: str) -> msgs.LaserScan:
    """The ``sensor_msgs/LaserScan`` of an lfcs :class:`~lfcs.scans.scan.LaserScan`."""
    ranges = np.asarray(scan.ranges, np.float32)
    n = len(ranges)
    range_max = float(scan.range_max) if math.isfinite(scan.range_max) else 0.0
    return msgs.LaserScan(_header(t, frame), float(scan.angle_min), float(scan.angle_max),
                          float(scan.angle_increment), float(scan.time_increment),
                          float(scan.time_increment) * max(n - 1, 0), float(scan.range_min),
                          range_max, ranges.tolist(), [])


def odom_msg(event, frame: str, child: str) -> msgs.Odometry:
    """The ``nav_msgs/Odometry`` of an :class:`~lfcs.scans.scan.OdometryEvent`."""
    x, y, yaw = event.pose
    v, w = event.twist if event.twist is not None else (0.0, 0.0)
    twist = msgs.TwistWithCovariance(msgs.Twist(msgs.Vector3(float(v)),
                                                msgs.Vector3(0.0, 0.0, float(w))))
    return msgs.Odometry(_header(event.t, frame), child,
                         msgs.PoseWithCovariance(pose_msg(x, y, yaw)), twist)


def transform(t: float, parent: str, child: str, pose, z: float = 0.0) -> msgs.TransformStamped:
    """``geometry_msgs/TransformStamped`` of ``child`` at ``pose = (x, y, yaw)`` in ``parent``."""
    x, y, yaw = pose
    return msgs.TransformStamped(_header(t, parent), child, msgs.Transform(
        msgs.Vector3(float(x), float(y), float(z)), yaw_quaternion(yaw)))


def tf_message(*transforms) -> msgs.TFMessage:
    return msgs.TFMessage(list(transforms))


def transform_pose(tf) -> tuple:
    """``(x, y, yaw)`` of a ``geometry_msgs/Transform``."""
    tr = tf.translation
    return float(tr.x), float(tr.y), yaw_of(tf.rotation)


def pose_stamped(est, frame: str) -> msgs.PoseWithCovarianceStamped:
    """``/lfcs/pose``: an :class:`~lfcs.localization.records.Estimate`, stamped with its scan."""
    return msgs.PoseWithCovarianceStamped(_header(est.t, frame), msgs.PoseWithCovariance(
        pose_msg(est.x, est.y, est.theta), covariance6(est.cov)))


def grid_msg(grid, frame: str, stamp: float = 0.0) -> msgs.OccupancyGrid:
    """``nav_msgs/OccupancyGrid`` of a :class:`lfcs.mapping.grid.OccupancyGrid`.

    Both store row 0 at the origin (lowest y), row-major along x.
    """
    rows, cols = grid.data.shape
    info = msgs.MapMetaData(to_time(stamp), float(grid.resolution), cols, rows,
                            pose_msg(grid.origin[0], grid.origin[1], 0.0))
    return msgs.OccupancyGrid(_header(stamp, frame), info,
                              np.asarray(grid.data, np.int8).reshape(-1).tolist())


def status_msg(doc: dict) -> msgs.String:
    """``/lfcs/status``: a ``std_msgs/String`` holding one JSON object."""
    return msgs.String(json.dumps(doc, separators=(",", ":"), allow_nan=False))
