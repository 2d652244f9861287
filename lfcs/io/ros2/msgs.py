"""The ROS 2 messages lfcs speaks, as Cyclone DDS IDL types (the wire layout).

On the wire a ROS 2 message ``pkg/msg/Name`` is the DDS type
``pkg::msg::dds_::Name_`` (the rmw_cyclonedds / rosidl_typesupport naming), in
XCDR1 little-endian with the ``.msg`` file's fields in their order: ``float64``
is :data:`types.float64`, ``string`` a Python ``str``, ``T[]`` a
:class:`types.sequence`, ``T[N]`` a :class:`types.array`.  Every type here is
checked field by field against the ``.msg`` definitions of
``ros2/common_interfaces`` (tests/data/ros2_msgs.txt, tests/test_ros2_msgs.py).

Only the messages of ``lfcs ros2`` are defined: builtin_interfaces/Time,
std_msgs/{Header, String}, geometry_msgs/{Point, Quaternion, Pose, Vector3,
Twist, PoseWithCovariance, TwistWithCovariance, PoseWithCovarianceStamped,
Transform, TransformStamped}, sensor_msgs/LaserScan, nav_msgs/{Odometry,
MapMetaData, OccupancyGrid}, tf2_msgs/TFMessage, rosgraph_msgs/Clock.
"""

# no ``from __future__ import annotations``: cyclonedds resolves the annotations itself

from dataclasses import dataclass, field

import cyclonedds.idl as idl
import cyclonedds.idl.annotations as annotate
import cyclonedds.idl.types as types

__all__ = ["Time", "Header", "String", "Point", "Quaternion", "Pose", "Vector3", "Twist",
           "PoseWithCovariance", "TwistWithCovariance", "PoseWithCovarianceStamped",
           "Transform", "TransformStamped", "LaserScan", "Odometry", "MapMetaData",
           "OccupancyGrid", "TFMessage", "Clock", "MESSAGES", "ros_name"]


def _zeros36():
    return [0.0] * 36


def ros_name(cls) -> str:
    """``pkg/msg/Name`` of an IDL type (its DDS name ``pkg::msg::dds_::Name_``)."""
    pkg, _, _, name = cls.__idl_typename__.split("::")
    return f"{pkg}/msg/{name[:-1]}"


@dataclass
@annotate.final
class Time(idl.IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: types.int32 = 0
    nanosec: types.uint32 = 0


@dataclass
@annotate.final
class Header(idl.IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
@annotate.final
class String(idl.IdlStruct, typename="std_msgs::msg::dds_::String_"):
    data: str = ""


@dataclass
@annotate.final
class Point(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: types.float64 = 0.0
    y: types.float64 = 0.0
    z: types.float64 = 0.0


@dataclass
@annotate.final
class Quaternion(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: types.float64 = 0.0
    y: types.float64 = 0.0
    z: types.float64 = 0.0
    w: types.float64 = 1.0


@dataclass
@annotate.final
class Pose(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass
@annotate.final
class Vector3(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: types.float64 = 0.0
    y: types.float64 = 0.0
    z: types.float64 = 0.0


@dataclass
@annotate.final
class Twist(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@dataclass
@annotate.final
class PoseWithCovariance(idl.IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"):
    pose: Pose = field(default_factory=Pose)
    covariance: types.array[types.float64, 36] = field(default_factory=_zeros36)


@dataclass
@annotate.final
class TwistWithCovariance(idl.IdlStruct,
                          typename="geometry_msgs::msg::dds_::TwistWithCovariance_"):
    twist: Twist = field(default_factory=Twist)
    covariance: types.array[types.float64, 36] = field(default_factory=_zeros36)


@dataclass
@annotate.final
class PoseWithCovarianceStamped(idl.IdlStruct,
                                typename="geometry_msgs::msg::dds_::PoseWithCovarianceStamped_"):
    header: Header = field(default_factory=Header)
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)


@dataclass
@annotate.final
class Transform(idl.IdlStruct, typename="geometry_msgs::msg::dds_::Transform_"):
    translation: Vector3 = field(default_factory=Vector3)
    rotation: Quaternion = field(default_factory=Quaternion)


@dataclass
@annotate.final
class TransformStamped(idl.IdlStruct, typename="geometry_msgs::msg::dds_::TransformStamped_"):
    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    transform: Transform = field(default_factory=Transform)


@dataclass
@annotate.final
class LaserScan(idl.IdlStruct, typename="sensor_msgs::msg::dds_::LaserScan_"):
    header: Header = field(default_factory=Header)
    angle_min: types.float32 = 0.0
    angle_max: types.float32 = 0.0
    angle_increment: types.float32 = 0.0
    time_increment: types.float32 = 0.0
    scan_time: types.float32 = 0.0
    range_min: types.float32 = 0.0
    range_max: types.float32 = 0.0
    ranges: types.sequence[types.float32] = field(default_factory=list)
    intensities: types.sequence[types.float32] = field(default_factory=list)


@dataclass
@annotate.final
class Odometry(idl.IdlStruct, typename="nav_msgs::msg::dds_::Odometry_"):
    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
    twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)


@dataclass
@annotate.final
class MapMetaData(idl.IdlStruct, typename="nav_msgs::msg::dds_::MapMetaData_"):
    map_load_time: Time = field(default_factory=Time)
    resolution: types.float32 = 0.0
    width: types.uint32 = 0
    height: types.uint32 = 0
    origin: Pose = field(default_factory=Pose)


@dataclass
@annotate.final
class OccupancyGrid(idl.IdlStruct, typename="nav_msgs::msg::dds_::OccupancyGrid_"):
    header: Header = field(default_factory=Header)
    info: MapMetaData = field(default_factory=MapMetaData)
    data: types.sequence[types.int8] = field(default_factory=list)


@dataclass
@annotate.final
class TFMessage(idl.IdlStruct, typename="tf2_msgs::msg::dds_::TFMessage_"):
    transforms: types.sequence[TransformStamped] = field(default_factory=list)


@dataclass
@annotate.final
class Clock(idl.IdlStruct, typename="rosgraph_msgs::msg::dds_::Clock_"):
    clock: Time = field(default_factory=Time)


#: Every message type here, by its ROS 2 name (``pkg/msg/Name``).
MESSAGES = {ros_name(cls): cls for cls in (
    Time, Header, String, Point, Quaternion, Pose, Vector3, Twist, PoseWithCovariance,
    TwistWithCovariance, PoseWithCovarianceStamped, Transform, TransformStamped, LaserScan,
    Odometry, MapMetaData, OccupancyGrid, TFMessage, Clock)}
