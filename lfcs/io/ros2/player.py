"""``lfcs ros2 play``: a log's events published as ROS 2 topics, at the log's pace.

Scans go to ``/scan`` (``sensor_msgs/LaserScan``, sensor-data QoS), odometry to
``/odom`` (``nav_msgs/Odometry``) and ``/tf`` (``odom -> base_link``), the log
time to ``/clock``; every message carries the log's stamp.  A scan that comes
with its own odometry pose (a CARMEN ``FLASER``) is preceded by an odometry
message of that pose at the scan's stamp, so that a subscriber sees the pose
the log attached.  Event ``k`` is published ``(t_k - t_0) / rate`` seconds after
the first (``rate`` 0: as fast as possible).
"""

from __future__ import annotations

import time

from lfcs.io.ros2 import convert, dds, msgs
from lfcs.scans.scan import OdometryEvent, ScanEvent

__all__ = ["LogPlayer", "window"]


def window(events, start: float = 0.0, duration: float | None = None):
    """The events from ``start`` seconds after the first one, for ``duration`` seconds."""
    t0 = None
    for ev in events:
        if t0 is None:
            t0 = ev.t
        if ev.t < t0 + start:
            continue
        if duration is not None and ev.t > t0 + start + duration:
            return
        yield ev


class LogPlayer:
    """Writers of the played topics.

    Parameters
    ----------
    participant : lfcs.io.ros2.dds.Participant
    names : dict
        ``scan``, ``odom``, ``tf``, ``tf_static``, ``clock`` topics; ``laser``,
        ``odom_frame``, ``base_frame`` frames.
    reliable_scans : bool
        Publish scans reliable (default: best effort, as laser drivers do).
    mounting : tuple, optional
        ``(x, y, yaw)`` of the laser on the robot, published once on ``/tf_static``.
    """

    def __init__(self, participant, names, *, reliable_scans=False, mounting=None):
        p, self.names = participant, names
        self.scan_writer = p.writer(names["/scan"], msgs.LaserScan,
                                    dds.DEFAULT if reliable_scans else dds.SENSOR_DATA)
        self.odom_writer = p.writer(names["/odom"], msgs.Odometry, dds.DEFAULT)
        self.tf_writer = p.writer(names["/tf"], msgs.TFMessage, dds.TF)
        self.clock_writer = p.writer(names["/clock"], msgs.Clock, dds.CLOCK)
        self.static_writer = None
        if mounting is not None:
            self.static_writer = p.writer(names["/tf_static"], msgs.TFMessage, dds.LATCHED)
            self.mounting = tuple(float(v) for v in mounting)
        self.published = {"scans": 0, "odometry": 0}

    def wait_for_subscribers(self, timeout: float, stopped=lambda: False) -> bool:
        """Wait up to ``timeout`` seconds until ``/scan`` and ``/odom`` have a reader each
        (DDS discovery takes a moment: best-effort samples written before are lost)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end and not stopped():
            if (self.scan_writer.get_matched_subscriptions()
                    and self.odom_writer.get_matched_subscriptions()):
                return True
            time.sleep(0.01)
        return False

    def publish(self, ev) -> float | None:
        """Publish one event now; returns the wall time (``time.perf_counter``) of a scan."""
        n = self.names
        self.clock_writer.write(msgs.Clock(convert.to_time(ev.t)))
        if isinstance(ev, OdometryEvent):
            self._odometry(ev)
            return None
        if not isinstance(ev, ScanEvent):
            return None
        if ev.odom_pose is not None:
            self._odometry(OdometryEvent(ev.t, tuple(ev.odom_pose)))
        if self.static_writer is not None:
            self.static_writer.write(convert.tf_message(convert.transform(
                ev.t, n["base_link"], n["laser"], self.mounting)))
            self.static_writer = None
        msg = convert.scan_msg(ev.scan, ev.t, n["laser"])
        sent = time.perf_counter()
        self.scan_writer.write(msg)
        self.published["scans"] += 1
        return sent

    def _odometry(self, ev) -> None:
        n = self.names
        self.odom_writer.write(convert.odom_msg(ev, n["odom"], n["base_link"]))
        self.tf_writer.write(convert.tf_message(convert.transform(
            ev.t, n["odom"], n["base_link"], ev.pose)))
        self.published["odometry"] += 1

    def play(self, events, rate: float = 1.0, *, stopped=lambda: False, on_scan=None) -> bool:
        """Publish ``events`` at ``rate`` times real time; False when ``stopped()`` cut it short.

        ``on_scan(t, wall)`` is called after each scan is written (``wall``:
        ``time.perf_counter()`` just before the write).
        """
        t0 = w0 = None
        for ev in events:
            if stopped():
                return False
            if t0 is None:
                t0, w0 = ev.t, time.perf_counter()
            if rate > 0:
                due = w0 + (ev.t - t0) / rate
                while (wait := due - time.perf_counter()) > 0:
                    if stopped():
                        return False
                    time.sleep(min(wait, 0.1))
            sent = self.publish(ev)
            if sent is not None and on_scan is not None:
                on_scan(ev.t, sent)
        return True
