"""Built-in plugin ``lfcs-bag-readers``: ROS 1 and ROS 2 bags (``ros1-bag``, ``ros2-bag``)."""

from __future__ import annotations

from lfcs.plugins.hookspecs import hookimpl


@hookimpl
def lfcs_register_log_readers(registry):
    from lfcs.io.logs.rosbag import BagReader, BagReaderParams

    registry.register("ros1-bag", BagReader, params=BagReaderParams, suffixes=(".bag",),
                      description="ROS 1 bags: sensor_msgs/LaserScan + nav_msgs/Odometry")
    registry.register("ros2-bag", BagReader, params=BagReaderParams,
                      suffixes=(".db3", ".mcap", "metadata.yaml"),
                      description="ROS 2 bags (directory with metadata.yaml, .db3, .mcap)")
