"""lfcs values <-> ROS 2 messages (:mod:`lfcs.io.ros2.convert`), names and domains
(:mod:`lfcs.io.ros2`, :mod:`lfcs.io.ros2.dds`): known answers and round trips."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

pytest.importorskip("cyclonedds", reason="cyclonedds is in lfcs's ros2 and test extras")

from lfcs.errors import ConfigError  # noqa: E402
from lfcs.io.ros2 import DEFAULT_NAMES, convert, msgs, remapped  # noqa: E402
from lfcs.io.ros2.dds import dds_topic, domain_id  # noqa: E402
from lfcs.mapping.grid import OccupancyGrid  # noqa: E402
from lfcs.scans.scan import LaserScan, OdometryEvent  # noqa: E402


@given(st.integers(0, 2**31 - 1), st.integers(0, 999_999_999))
def test_a_stamp_survives_seconds_and_back(sec, nanosec):
    t = convert.from_time(msgs.Time(sec, nanosec))
    back = convert.to_time(t)
    assert 0 <= back.nanosec < 1_000_000_000
    assert convert.from_time(back) == t            # the very float the bag reader computes


def test_stamps_known_answers():
    assert convert.to_time(976052890.25) == msgs.Time(976052890, 250_000_000)
    assert convert.to_time(1.9999999999) == msgs.Time(2, 0)       # rounds up into the next s
    assert convert.from_time(msgs.Time(3, 500_000_000)) == 3.5


@given(st.floats(-math.pi, math.pi, exclude_max=True))
def test_yaw_quaternion_round_trip(yaw):
    q = convert.yaw_quaternion(yaw)
    assert q.x == q.y == 0.0 and math.isclose(q.z ** 2 + q.w ** 2, 1.0)
    assert abs(math.remainder(convert.yaw_of(q) - yaw, math.tau)) < 1e-12


def test_covariance_is_6x6_row_major_x_y_z_roll_pitch_yaw():
    c3 = np.array([[1.0, 2.0, 3.0], [2.0, 5.0, 6.0], [3.0, 6.0, 9.0]])
    c6 = convert.covariance6(c3)
    assert len(c6) == 36
    assert (c6[0], c6[1], c6[5], c6[6], c6[7], c6[11], c6[30], c6[31], c6[35]) == \
        (1.0, 2.0, 3.0, 2.0, 5.0, 6.0, 3.0, 6.0, 9.0)
    assert sum(c6) == c3.sum()                      # nothing in the z, roll, pitch rows
    assert np.array_equal(convert.covariance3(c6), c3)


def test_pose_stamped_is_in_map_at_the_scan_stamp():
    from lfcs.localization.records import Estimate

    est = Estimate(100.5, 1.0, 2.0, math.pi / 2, np.diag([0.1, 0.2, 0.3]), 3, 2, 1.5, False, 2)
    msg = convert.pose_stamped(est, "map")
    assert msg.header == msgs.Header(msgs.Time(100, 500_000_000), "map")
    p = msg.pose.pose
    assert (p.position.x, p.position.y, p.position.z) == (1.0, 2.0, 0.0)
    assert p.orientation.z == pytest.approx(math.sqrt(0.5))
    assert msg.pose.covariance[35] == 0.3


def test_grid_rows_start_at_the_origin_row_major_along_x():
    data = np.array([[0, 100, -1], [100, 0, 0]], np.int8)     # row 0: the bottom (lowest y)
    msg = convert.grid_msg(OccupancyGrid(data, 0.5, (-1.0, 2.0)), "map")
    assert (msg.info.width, msg.info.height, msg.info.resolution) == (3, 2, 0.5)
    assert (msg.info.origin.position.x, msg.info.origin.position.y) == (-1.0, 2.0)
    assert msg.data == [0, 100, -1, 100, 0, 0]
    assert msgs.OccupancyGrid.deserialize(msg.serialize()).data == msg.data


def test_a_scan_and_odometry_come_back_as_the_bag_reader_reads_them():
    scan = LaserScan(np.array([1.5, 0.0, np.inf, 2.25]), -0.5, 0.25, 0.1, 30.0, 7.0, 0.001)
    msg = msgs.LaserScan.deserialize(convert.scan_msg(scan, 7.0, "laser").serialize())
    ev = convert.scan_event(msg, convert.from_time(msg.header.stamp))
    assert ev.t == 7.0 and np.array_equal(ev.scan.ranges, scan.ranges)
    assert (ev.scan.angle_min, ev.scan.angle_increment, ev.scan.range_max) == (-0.5, 0.25, 30.0)
    assert msg.angle_max == pytest.approx(0.25) and msg.scan_time == pytest.approx(0.003)
    odo = OdometryEvent(7.0, (1.0, -2.0, 0.75), (0.5, -0.1))
    back = convert.odom_event(convert.odom_msg(odo, "odom", "base_link"), 7.0)
    assert back.pose == pytest.approx(odo.pose, abs=1e-15) and back.twist == odo.twist


def test_status_is_one_json_object_without_nan():
    assert convert.status_msg({"state": "tracking", "nis": 1.5}).data == \
        '{"state":"tracking","nis":1.5}'
    with pytest.raises(ValueError):
        convert.status_msg({"nis": math.nan})


def test_topic_names_as_rmw_cyclonedds_and_errors():
    assert dds_topic("/scan") == "rt/scan" and dds_topic("lfcs/pose") == "rt/lfcs/pose"
    for bad in ("", "/", "/a b", "/1scan", "/a//b", "/a__b", "/scan/"):
        with pytest.raises(ConfigError):
            dds_topic(bad)


def test_remapping_topics_and_frames():
    names = remapped(["/scan:=/front/scan", "base_link:=base_footprint"])
    assert names["/scan"] == "/front/scan" and names["base_link"] == "base_footprint"
    assert names["/odom"] == DEFAULT_NAMES["/odom"]
    for bad in (["/scan=/x"], ["/nope:=/x"], ["/scan:="], ["/scan:=not valid"], ["map:=a b"]):
        with pytest.raises(ConfigError):
            remapped(bad)


def test_ros_domain_id():
    assert domain_id({}) == 0 and domain_id({"ROS_DOMAIN_ID": " 42 "}) == 42
    for bad in ("-1", "233", "x", "1.5"):
        with pytest.raises(ConfigError):
            domain_id({"ROS_DOMAIN_ID": bad})
