"""ROS 1 / ROS 2 bags through rosbags: real intel.bag, written bags, bad bags."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import shared_file

from lfcs.errors import InputError
from lfcs.io.logs.rosbag import bag_topics, is_ros2_bag_dir, quaternion_yaw, read_bag
from lfcs.plugins.manager import load_registries
from lfcs.scans.scan import OdometryEvent, ScanEvent
from lfcs.testing import check_log_reader

SCAN, ODOM = "sensor_msgs/msg/LaserScan", "nav_msgs/msg/Odometry"


def _typestore(ros2: bool):
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE if ros2 else Stores.ROS1_NOETIC)


def _scan_msg(ts, sec, nanosec, ranges):
    T = ts.types
    Header, stamp = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)
    ros1 = {"seq": 0} if "seq" in Header.__dataclass_fields__ else {}
    header = Header(**ros1, stamp=stamp, frame_id="laser")
    return T[SCAN](header=header, angle_min=-1.0, angle_max=1.0, angle_increment=0.5,
                   time_increment=0.001, scan_time=0.1, range_min=0.1, range_max=10.0,
                   ranges=np.asarray(ranges, dtype=np.float32),
                   intensities=np.zeros(0, dtype=np.float32)), header


def _odom_msg(ts, header, x, y, yaw):
    T = ts.types
    pose = T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2),
                                                      w=math.cos(yaw / 2)))
    twist = T["geometry_msgs/msg/Twist"](linear=T["geometry_msgs/msg/Vector3"](x=0.3, y=0.0, z=0.0),
                                         angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.1))
    return T[ODOM](header=header, child_frame_id="base_link",
                   pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
                   twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=np.zeros(36)))


def write_bag(path, *, ros2=True, storage="sqlite3", scan_topics=("/scan",), n=5):
    """A small bag: n scans per scan topic and n odometry messages, 0.1 s apart."""
    ts = _typestore(ros2)
    if ros2:
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        writer, serialize = Writer(path, version=9, storage_plugin=plugin), ts.serialize_cdr
    else:
        from rosbags.rosbag1 import Writer

        writer, serialize = Writer(path), ts.serialize_ros1
    with writer:
        scans = [writer.add_connection(t, SCAN, typestore=ts) for t in scan_topics]
        odom = writer.add_connection("/odom", ODOM, typestore=ts)
        for i in range(n):
            ns = 1_000_000_000 + i * 100_000_000
            msg, header = _scan_msg(ts, 1, i * 100_000_000, [1.0 + i, 2.0, float("nan"), 0.0, 5.0])
            for conn in scans:
                writer.write(conn, ns, serialize(msg, SCAN))
            omsg = _odom_msg(ts, header, 0.1 * i, -0.2 * i, 3.1 + 0.02 * i)
            writer.write(odom, ns + 1, serialize(omsg, ODOM))
    return path


def test_quaternion_yaw():
    yaw = np.array([-3.0, -1.0, 0.0, 0.5, 3.1])
    got = quaternion_yaw(0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2))
    np.testing.assert_allclose(got, yaw, atol=1e-12)
    assert quaternion_yaw(0.0, 0.0, 1.0, 0.0) == -math.pi  # +pi wraps to [-pi, pi)


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_ros2_bag_round_trip(tmp_path, storage):
    bag = write_bag(tmp_path / "run", storage=storage)
    assert is_ros2_bag_dir(bag)
    events = list(read_bag(bag))
    scans = [e for e in events if isinstance(e, ScanEvent)]
    odoms = [e for e in events if isinstance(e, OdometryEvent)]
    assert len(scans) == 5 and len(odoms) == 5
    assert [e.t for e in events] == sorted(e.t for e in events)
    assert scans[2].t == pytest.approx(1.2, abs=1e-9)
    np.testing.assert_array_equal(scans[2].scan.ranges, [3.0, 2.0, np.nan, 0.0, 5.0])
    assert scans[2].scan.valid().tolist() == [True, True, False, False, True]
    assert scans[0].scan.time_increment == pytest.approx(0.001)
    x, y, theta = odoms[4].pose
    assert (x, y) == pytest.approx((0.4, -0.8))
    assert theta == pytest.approx(3.18 - 2 * math.pi)  # yaw wrapped to [-pi, pi)
    assert odoms[4].twist == pytest.approx((0.3, 0.1))
    storage_file = next(p for p in bag.iterdir() if p.suffix in (".db3", ".mcap"))
    assert len(list(read_bag(storage_file))) == 10  # the storage file names its bag
    assert len(list(read_bag(bag / "metadata.yaml"))) == 10  # and so does its metadata


def test_ros1_bag_written_and_read(tmp_path):
    bag = write_bag(tmp_path / "run.bag", ros2=False)
    assert bag_topics(bag) == {"/scan": SCAN, "/odom": ODOM}
    events = list(read_bag(bag))
    assert sum(isinstance(e, ScanEvent) for e in events) == 5


def test_topic_selection(tmp_path):
    bag = write_bag(tmp_path / "two", scan_topics=("/front", "/rear"))
    with pytest.raises(InputError, match=r"several sensor_msgs/msg/LaserScan topics \(/front, /rear\)"):
        list(read_bag(bag))
    assert sum(isinstance(e, ScanEvent) for e in read_bag(bag, scan_topic="/rear")) == 5
    with pytest.raises(InputError, match=r"no topic '/side'.*/front, /rear"):
        list(read_bag(bag, scan_topic="/side"))
    with pytest.raises(InputError, match="has type nav_msgs/msg/Odometry"):
        list(read_bag(bag, scan_topic="/odom"))
    assert len(list(read_bag(bag, scan_topic="/front"))) == 10  # + the only odometry topic


def test_reader_plugins_conform(tmp_path):
    registry = load_registries().log_readers
    assert registry.for_suffix("x.bag").name == "ros1-bag"
    assert registry.for_suffix("x/y.mcap").name == "ros2-bag"
    bag = write_bag(tmp_path / "run")
    reader = registry.create("ros2-bag", {"scan_topic": "/scan"})
    assert check_log_reader(reader, bag) == {"scans": 5, "odometry": 5}
    with pytest.raises(Exception, match="extra|Extra"):
        registry.create("ros2-bag", {"topic": "/scan"})


def test_bad_bags(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        list(read_bag(tmp_path / "missing.bag"))
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"#ROSBAG V2.0\n" + b"\x00garbage" * 100)
    with pytest.raises(InputError, match="not a readable ROS bag"):
        list(read_bag(junk))
    (tmp_path / "empty_dir").mkdir()
    with pytest.raises(InputError, match="no metadata.yaml"):
        list(read_bag(tmp_path / "empty_dir"))


@pytest.mark.realdata
def test_truncated_real_bag(tmp_path):
    intel = shared_file("bags/intel.bag")
    cut = tmp_path / "cut.bag"
    cut.write_bytes(intel.read_bytes()[:400_000])
    with pytest.raises(InputError) as info:
        list(read_bag(cut))
    assert str(cut) in str(info.value)


@pytest.mark.realdata
def test_intel_bag_every_scan_and_odometry():
    intel = shared_file("bags/intel.bag")
    reader = load_registries().log_readers.create("ros1-bag")
    counts, last, beams = {ScanEvent: 0, OdometryEvent: 0}, -math.inf, set()
    for event in reader.read(intel):
        counts[type(event)] += 1
        assert event.t >= last
        last = event.t
        if isinstance(event, ScanEvent):
            beams.add(len(event.scan))
        else:
            assert -math.pi <= event.pose[2] < math.pi
    # the data README: 13631 scans of 180 beams; odometry at twice the scan rate
    assert counts == {ScanEvent: 13631, OdometryEvent: 26915} and beams == {180}
    assert reader.skipped == 0


def test_lfcs_run_reads_a_ros2_bag_directory(tmp_path):
    from conftest import run_cli

    from lfcs.io.maps.mapjson import write_map
    from lfcs.simulation.simple import room_map

    write_map(room_map(), tmp_path / "room.json")
    bag = write_bag(tmp_path / "bagdir")
    result = run_cli("run", "--map", tmp_path / "room.json", "--log", bag,
                     "--out", tmp_path / "t.csv")
    assert result.code == 0, result
    assert "scans read: 5, odometry messages read: 5" in result.err + result.out
