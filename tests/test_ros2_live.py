"""The localization node's input policy (:class:`lfcs.io.ros2.live.LiveInput`), with fake
DDS readers: stamp order whatever the arrival order, old scans dropped, a lagging queue
dropped whole, odometry gaps flagged, malformed messages counted, a jump back in time and
/initialpose end the run, /tf odometry and the /tf_static mounting."""

import math

import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is in lfcs's ros2 and test extras")

from lfcs.io.ros2 import DEFAULT_NAMES, convert, msgs  # noqa: E402
from lfcs.io.ros2.live import LiveInput  # noqa: E402
from lfcs.scans.scan import LaserScan, OdometryEvent, ScanEvent  # noqa: E402


class FakeReader:
    def __init__(self):
        self.queue = []

    def take(self, N=1):
        out, self.queue = self.queue[:N], self.queue[N:]
        return out


class FakeWaitset:
    def __init__(self, feed):
        self.feed = feed

    def wait(self, timeout_ns):
        self.feed()


class FakeParticipant:
    """Readers by topic; :meth:`feed` hands the next batch of samples on each wait."""

    def __init__(self, batches):
        self.readers, self.batches = {}, list(batches)

    def reader(self, name, msgtype, depth=10, latched=False):
        return self.readers.setdefault(name, FakeReader())

    def waitset(self, readers):
        return FakeWaitset(self.feed)

    def feed(self):
        """The next batch; none left: stop the input (the test's loops end by themselves)."""
        if not self.batches:
            self.live.stop()
            return
        for topic, msg in self.batches.pop(0):
            self.readers[topic].queue.append(msg)


def scan(t, n=5, frame="laser"):
    ev = ScanEvent(t, LaserScan([1.0] * n, -0.5, 0.25, 0.0, 10.0, t))
    return convert.scan_msg(ev.scan, t, frame)


def odom(t, x):
    return convert.odom_msg(OdometryEvent(t, (x, 0.0, 0.0), (0.0, 0.0)), "odom", "base_link")


def run(batches, limit=50, **options):
    """The events :meth:`LiveInput.events` yields (stopping once the batches are used up)."""
    p = FakeParticipant(batches)
    live = p.live = LiveInput(p, DEFAULT_NAMES, **options)
    out = []
    for ev in live.events():
        out.append(ev)
        if len(out) >= limit:
            break
    return live, out


def kinds(events):
    return [(type(e).__name__[0], round(e.t, 3)) for e in events]


def test_odometry_is_released_in_stamp_order_around_each_scan():
    # odometry stamped after the scan arrives first: held until a later scan needs it
    live, out = run([[("/odom", odom(1.0, 0.1)), ("/odom", odom(1.2, 0.2)),
                      ("/scan", scan(1.1))], [("/scan", scan(1.3))], []])
    assert kinds(out) == [("O", 1.0), ("S", 1.1), ("O", 1.2), ("S", 1.3)]
    assert live.counts["scans_processed"] == 2 and live.counts["odom_received"] == 2


def test_a_scan_older_than_the_last_is_dropped_and_counted():
    live, out = run([[("/odom", odom(0.9, 0.0)), ("/scan", scan(1.0))],
                     [("/scan", scan(0.5))], [("/scan", scan(1.5))], []])
    assert kinds(out) == [("O", 0.9), ("S", 1.0), ("S", 1.5)]
    assert live.counts["dropped_old"] == 1


def test_a_jump_back_in_time_ends_the_run_and_resets():
    live, out = run([[("/odom", odom(99.0, 0.0)), ("/scan", scan(100.0))],
                     [("/odom", odom(1.0, 0.0)), ("/scan", scan(1.2))], []], time_jump=5.0)
    assert kinds(out) == [("O", 99.0), ("S", 100.0)]
    assert live.ended.kind == "time" and live.counts["time_resets"] == 1
    again = list(live.events(live.ended))       # the next run starts from the new epoch
    assert kinds(again[:2]) == [("O", 1.0), ("S", 1.2)]


def test_a_lagging_queue_drops_whole_scans_keeping_the_newest(monkeypatch):
    import lfcs.io.ros2.live as live_mod

    clock = [0.0]
    monkeypatch.setattr(live_mod.time, "monotonic", lambda: clock[0])
    p = FakeParticipant([[("/scan", scan(1.0 + 0.1 * k)) for k in range(5)], []])
    live = p.live = LiveInput(p, DEFAULT_NAMES, max_lag=0.5)
    events = live.events()
    assert round(next(events).t, 3) == 1.0        # taken at 0 s, processed at once
    clock[0] = 10.0                                # ... which took 10 s (wall)
    assert round(next(events).t, 3) == 1.4         # the newest; the 3 between: dropped
    assert live.counts["dropped_behind"] == 3
    clock[0] = 10.2
    live2 = FakeParticipant([[("/scan", scan(2.0)), ("/scan", scan(2.1))], []])
    live2.live = LiveInput(live2, DEFAULT_NAMES, max_lag=0.5)
    burst = live2.live.events()                    # a burst cleared in time: nothing dropped
    assert [round(next(burst).t, 3) for _ in range(2)] == [2.0, 2.1]


def test_an_odometry_gap_is_flagged_not_extrapolated():
    live, out = run([[("/odom", odom(1.0, 0.0)), ("/scan", scan(1.1))],
                     [("/scan", scan(3.0))], []], odom_timeout=0.5)
    assert kinds(out) == [("O", 1.0), ("S", 1.1), ("S", 3.0)]
    assert live.odom_gap and live.counts["odom_gaps"] == 1


def test_malformed_messages_are_dropped_and_counted():
    bad_scan = scan(1.0)
    bad_scan.ranges = []                             # no beams
    bad_odom = odom(1.0, 0.0)
    bad_odom.pose.pose.position.x = math.nan
    live, out = run([[("/odom", bad_odom), ("/scan", bad_scan), ("/scan", scan(1.2))], []])
    assert kinds(out) == [("S", 1.2)] and live.counts["rejected"] == 2


def test_initialpose_ends_the_run_with_the_pose_and_its_covariance():
    msg = msgs.PoseWithCovarianceStamped()
    msg.header.frame_id = "map"
    msg.pose.pose.position.x, msg.pose.pose.position.y = 2.0, 3.0
    msg.pose.pose.orientation = convert.yaw_quaternion(0.5)
    msg.pose.covariance = convert.covariance6([[0.1, 0, 0], [0, 0.2, 0], [0, 0, 0.05]])
    live, out = run([[("/odom", odom(1.0, 0.0)), ("/scan", scan(1.1))],
                     [("/initialpose", msg)], [("/scan", scan(1.2))]])
    assert live.ended.kind == "initialpose"
    assert live.ended.pose == pytest.approx((2.0, 3.0, 0.5))
    assert live.ended.cov.diagonal() == pytest.approx([0.1, 0.2, 0.05])
    assert [e.t for e in live.events(live.ended)][:2] == [1.0, pytest.approx(1.2)]


def test_initialpose_in_another_frame_or_not_positive_definite_is_refused():
    wrong = msgs.PoseWithCovarianceStamped()
    wrong.header.frame_id = "odom"
    wrong.pose.covariance = convert.covariance6([[1, 0, 0], [0, 1, 0], [0, 0, 1]])
    flat = msgs.PoseWithCovarianceStamped()
    flat.header.frame_id = "map"                     # all-zero covariance
    live, _ = run([[("/initialpose", wrong), ("/initialpose", flat), ("/scan", scan(1.0))], []])
    assert live.ended.kind == "stop" and live.counts["rejected"] == 2


def test_odometry_from_tf_and_the_mounting_from_tf_static():
    tf = convert.tf_message(convert.transform(1.0, "odom", "base_link", (1.0, 2.0, 0.3)),
                            convert.transform(1.0, "map", "odom", (9.0, 9.0, 0.0)))
    static = convert.tf_message(convert.transform(0.0, "base_link", "mount", (0.2, 0.0, 0.0)),
                                convert.transform(0.0, "mount", "laser", (0.0, 0.1, math.pi)))
    live, out = run([[("/tf_static", static), ("/tf", tf), ("/scan", scan(1.1))], []],
                    odom_from_tf=True)
    assert kinds(out) == [("O", 1.0), ("S", 1.1)]
    assert out[0].pose == pytest.approx((1.0, 2.0, 0.3))
    x, y, yaw = live.mounting("base_link")
    assert (x, y) == pytest.approx((0.2, 0.1)) and abs(math.remainder(yaw - math.pi,
                                                                      math.tau)) < 1e-12
    assert live.mounting("elsewhere") is None
