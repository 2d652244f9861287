"""Built-in plugin: log readers ``ros1-bag``, ``ros2-bag`` and ``jsonl``.

Readers are :class:`~lfcs.components.LogReader`: ``read(path)`` streams
time-ordered :class:`~lfcs.scan.OdometryEvent` / :class:`~lfcs.scan.ScanEvent`.
After a read, ``reader.skipped`` counts the events dropped under
``on_backwards = "skip"`` and ``reader.backwards`` those found going back in
time.  The default ``"pass"`` leaves the policy to the consumer: ``lfcs run``
skips and counts them (``[log] on_time_backwards``).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from lfcs.hookspecs import hookimpl

__all__ = ["BagReaderParams", "JsonlReaderParams", "BagReader", "JsonlReader"]

#: The ``on_backwards`` policy shared by both readers' parameters.
OnBackwards = Annotated[Literal["pass", "error", "skip"], Field(
    description="a timestamp going backwards: pass it on (lfcs run then applies "
    "[log] on_time_backwards), error, or skip and count")]


class BagReaderParams(BaseModel):
    """Parameters of ``ros1-bag`` / ``ros2-bag``."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    scan_topic: str | None = Field(None, description="sensor_msgs/LaserScan topic "
                                   "(default: the only one, or /scan)")
    odom_topic: str | None = Field(None, description="nav_msgs/Odometry topic "
                                   "(default: the only one, or /odom; none: scans only)")
    on_backwards: OnBackwards = "pass"


class JsonlReaderParams(BaseModel):
    """Parameters of ``jsonl``."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    on_backwards: OnBackwards = "pass"


class BagReader:
    """Scans and odometry of a ROS 1 or ROS 2 bag (through ``rosbags``)."""

    def __init__(self, params: BagReaderParams):
        self.params = params
        self.skipped = self.backwards = 0

    def read(self, path):
        from lfcs.io.jsonl_log import TimeOrder
        from lfcs.io.rosbag import read_bag

        p = self.params
        order = TimeOrder(path, p.on_backwards)
        try:
            yield from read_bag(path, p.scan_topic, p.odom_topic, order=order)
        finally:
            self.skipped, self.backwards = order.skipped, order.backwards


class JsonlReader:
    """Events of an lfcs JSON-lines log (``.jsonl``, ``.jsonl.gz``)."""

    def __init__(self, params: JsonlReaderParams):
        self.params = params
        self.skipped = self.backwards = 0

    def read(self, path):
        from lfcs.io.jsonl_log import TimeOrder, read_jsonl_log

        order = TimeOrder(path, self.params.on_backwards)
        try:
            yield from read_jsonl_log(path, order=order)
        finally:
            self.skipped, self.backwards = order.skipped, order.backwards


@hookimpl
def lfcs_register_log_readers(registry):
    registry.register("ros1-bag", BagReader, params=BagReaderParams, suffixes=(".bag",),
                      description="ROS 1 bags: sensor_msgs/LaserScan + nav_msgs/Odometry")
    registry.register("ros2-bag", BagReader, params=BagReaderParams,
                      suffixes=(".db3", ".mcap", "metadata.yaml"),
                      description="ROS 2 bags (directory with metadata.yaml, .db3, .mcap)")
    registry.register("jsonl", JsonlReader, params=JsonlReaderParams,
                      suffixes=(".jsonl", ".jsonl.gz"),
                      description="lfcs JSON-lines logs (odom and scan records)")
