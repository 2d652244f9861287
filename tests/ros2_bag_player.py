"""A third-party-style ROS 2 player (no lfcs import): a bag's /scan and /odom over Cyclone DDS.

``python ros2_bag_player.py BAG RATE``: reads the bag with ``rosbags`` and
publishes each message as it is (its own header stamps, quaternions, ranges)
with its own IDL types under the rmw_cyclonedds names, at RATE times real
time: /scan best effort (a laser driver's sensor-data QoS), /odom reliable.
Waits (bounded) for the subscribers to match first.
"""

import sys
import time
from dataclasses import dataclass
from pathlib import Path

import cyclonedds.idl as idl
import cyclonedds.idl.annotations as annotate
import cyclonedds.idl.types as types
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.topic import Topic
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore


@dataclass
@annotate.final
class Time(idl.IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: types.int32
    nanosec: types.uint32


@dataclass
@annotate.final
class Header(idl.IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
@annotate.final
class LaserScan(idl.IdlStruct, typename="sensor_msgs::msg::dds_::LaserScan_"):
    header: Header
    angle_min: types.float32
    angle_max: types.float32
    angle_increment: types.float32
    time_increment: types.float32
    scan_time: types.float32
    range_min: types.float32
    range_max: types.float32
    ranges: types.sequence[types.float32]
    intensities: types.sequence[types.float32]


@dataclass
@annotate.final
class Vec(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: types.float64
    y: types.float64
    z: types.float64


@dataclass
@annotate.final
class Point(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: types.float64
    y: types.float64
    z: types.float64


@dataclass
@annotate.final
class Quat(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: types.float64
    y: types.float64
    z: types.float64
    w: types.float64


@dataclass
@annotate.final
class Pose(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quat


@dataclass
@annotate.final
class PoseCov(idl.IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"):
    pose: Pose
    covariance: types.array[types.float64, 36]


@dataclass
@annotate.final
class Twist(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vec
    angular: Vec


@dataclass
@annotate.final
class TwistCov(idl.IdlStruct, typename="geometry_msgs::msg::dds_::TwistWithCovariance_"):
    twist: Twist
    covariance: types.array[types.float64, 36]


@dataclass
@annotate.final
class Odometry(idl.IdlStruct, typename="nav_msgs::msg::dds_::Odometry_"):
    header: Header
    child_frame_id: str
    pose: PoseCov
    twist: TwistCov


def header(h):
    return Header(Time(h.stamp.sec, h.stamp.nanosec), h.frame_id)


def scan(m):
    return LaserScan(header(m.header), m.angle_min, m.angle_max, m.angle_increment,
                     m.time_increment, m.scan_time, m.range_min, m.range_max,
                     m.ranges.tolist(), m.intensities.tolist())


def odometry(m):
    p, q, t = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
    return Odometry(header(m.header), m.child_frame_id, PoseCov(
        Pose(Point(p.x, p.y, p.z), Quat(q.x, q.y, q.z, q.w)), m.pose.covariance.tolist()),
        TwistCov(Twist(Vec(t.linear.x, t.linear.y, t.linear.z),
                       Vec(t.angular.x, t.angular.y, t.angular.z)),
                 m.twist.covariance.tolist()))


def main(bag, rate):
    dp = DomainParticipant(int(__import__("os").environ.get("ROS_DOMAIN_ID", "0")))
    scans = DataWriter(dp, Topic(dp, "rt/scan", LaserScan),
                       qos=Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(5)))
    odom = DataWriter(dp, Topic(dp, "rt/odom", Odometry),
                      qos=Qos(Policy.Reliability.Reliable(0), Policy.History.KeepLast(10)))
    end = time.monotonic() + 60
    while time.monotonic() < end and not (scans.get_matched_subscriptions()
                                          and odom.get_matched_subscriptions()):
        time.sleep(0.01)
    store = get_typestore(Stores.LATEST)
    with AnyReader([Path(bag)], default_typestore=store) as reader:
        wanted = [c for c in reader.connections if c.topic in ("/scan", "/odom")]
        t0 = w0 = None
        for conn, stamp_ns, raw in reader.messages(connections=wanted):
            if t0 is None:
                t0, w0 = stamp_ns * 1e-9, time.monotonic()
            delay = w0 + (stamp_ns * 1e-9 - t0) / rate - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            msg = reader.deserialize(raw, conn.msgtype)
            (scans if conn.topic == "/scan" else odom).write(
                scan(msg) if conn.topic == "/scan" else odometry(msg))
    time.sleep(0.5)          # let the last samples go out before the writers are deleted


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]))
