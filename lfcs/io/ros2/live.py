"""Live input of the localization node: DDS samples in, time-ordered lfcs events out.

:class:`LiveInput` reads ``/scan``, ``/odom`` (or ``odom -> base_link`` from
``/tf``), ``/initialpose`` and ``/tf_static`` and yields the
:class:`~lfcs.scans.scan.OdometryEvent` / :class:`~lfcs.scans.scan.ScanEvent`
stream :func:`lfcs.localize` consumes, converted exactly as the bag reader
converts the same messages.  Odometry is held until a scan needs it, so the
events reach the filter in stamp order whatever order the two topics arrive
in.  Policy under real conditions (every case counted in :attr:`LiveInput.counts`):

* a scan older than the last one processed is dropped (``dropped_old``); one
  older by more than ``time_jump`` seconds means the source restarted (a log
  replayed again, a simulator reset): the run restarts (``time_resets``);
* when the node falls behind -- the next scan to process has waited more
  than ``max_lag`` seconds (wall time, since it was taken from DDS) and a
  newer one is queued -- the older scans are dropped whole
  (``dropped_behind``): the lag stays bounded (a burst that the node clears
  in time, e.g. a publisher catching up, drops nothing);
* a scan whose latest odometry is more than ``odom_timeout`` seconds older is
  flagged (``odom_gap``, ``odom_gaps``): the filter holds the last odometry
  pose, it never extrapolates it;
* a malformed message (non-finite fields, no beams) is dropped (``rejected``);
* every queue is bounded (the DDS readers keep the last ``depth`` samples,
  held odometry at most :data:`MAX_HELD`): memory stays flat.

A restarted publisher is matched again by DDS discovery; nothing to do here.
"""

from __future__ import annotations

import collections
import math
import time

import numpy as np

from lfcs.errors import InputError
from lfcs.io.ros2 import convert, msgs
from lfcs.localization.se2 import compose_pose
from lfcs.scans.scan import OdometryEvent

__all__ = ["LiveInput", "Restart", "MAX_HELD", "MAX_SCANS"]

#: Most odometry events held while waiting for a scan, and most scans queued.
MAX_HELD, MAX_SCANS = 2000, 200
_COUNTS = ("scans_received", "scans_processed", "dropped_old", "dropped_behind", "rejected",
           "odom_received", "odom_gaps", "time_resets", "initial_poses")


class Restart:
    """Why :meth:`LiveInput.events` ended: ``kind`` ``"initialpose"`` (``pose``, ``cov``),
    ``"time"`` (the source went back in time) or ``"stop"``."""

    def __init__(self, kind, pose=None, cov=None):
        self.kind, self.pose, self.cov = kind, pose, cov


class LiveInput:
    """Time-ordered events from the DDS readers (see the module docstring).

    Parameters
    ----------
    participant : lfcs.io.ros2.dds.Participant
    names : dict
        ``scan``, ``odom``, ``tf``, ``tf_static``, ``initialpose`` topics and the
        ``map``, ``odom_frame``, ``base_frame`` frame names.
    odom_from_tf : bool
        Odometry from ``odom_frame -> base_frame`` on ``/tf`` instead of ``/odom``.
    depth : int
        DDS reader queue (keep last), samples.
    max_lag : float
        Longest wait of a scan in the queue, wall seconds (see the module docstring).
    odom_timeout, time_jump : float
        Seconds of sensor time (see the module docstring).
    poll : float
        Longest wait for data, seconds (how soon a stop request is seen).
    """

    def __init__(self, participant, names, *, odom_from_tf=False, depth=20, max_lag=0.5,
                 odom_timeout=0.5, time_jump=5.0, poll=0.05):
        self.names, self.odom_from_tf = names, odom_from_tf
        self.max_lag, self.odom_timeout, self.time_jump = max_lag, odom_timeout, time_jump
        p = participant
        self.scan_reader = p.reader(names["/scan"], msgs.LaserScan, depth)
        self.odom_reader = (p.reader(names["/tf"], msgs.TFMessage, 10 * depth) if odom_from_tf
                            else p.reader(names["/odom"], msgs.Odometry, 10 * depth))
        self.pose_reader = p.reader(names["/initialpose"], msgs.PoseWithCovarianceStamped, 5)
        self.static_reader = p.reader(names["/tf_static"], msgs.TFMessage, 100, latched=True)
        readers = (self.scan_reader, self.odom_reader, self.pose_reader, self.static_reader)
        self.waitset = p.waitset(readers)
        self.poll_ns = int(poll * 1e9)
        self.counts = dict.fromkeys(_COUNTS, 0)
        self.scans = collections.deque()
        self.held = collections.deque(maxlen=MAX_HELD)
        self.static = {}                 # child frame -> (parent, (x, y, yaw))
        self.last_t = -math.inf          # stamp of the last scan handed on
        self.last_odom = None            # the latest odometry event handed on
        self.odom_gap = False
        self.frame = None                # the scans' frame_id
        self._stop = False

    # ------------------------------------------------------------------ control
    def stop(self) -> None:
        """Make :meth:`events` return at its next poll (a signal handler may call it)."""
        self._stop = True

    @property
    def stopped(self) -> bool:
        return self._stop

    def mounting(self, base_frame: str):
        """``(x, y, yaw)`` of the scans' frame in ``base_frame`` from ``/tf_static``, or None."""
        self._take_static()
        frame, pose = self.frame, (0.0, 0.0, 0.0)
        for _ in range(64):              # walk up the static tree to base_frame
            if frame == base_frame:
                return pose
            if frame not in self.static:
                return None
            frame, up = self.static[frame]
            pose = compose_pose(up, pose)
        return None

    def wait_first_scan(self) -> bool:
        """Block until a scan is queued (its frame known); False when stopped first."""
        while not self._stop and not self.scans:
            self.waitset.wait(self.poll_ns)
            self._take()
        return bool(self.scans)

    # ------------------------------------------------------------------ events
    def events(self, restart: Restart | None = None):
        """Yield events until a stop, an ``/initialpose`` or a jump back in time.

        The :class:`Restart` saying why is :attr:`ended` afterwards.  A restarted
        run is first given the latest odometry (``restart`` is the previous end).
        """
        self.ended = None
        if restart is not None and restart.kind == "initialpose" and self.last_odom is not None:
            yield self.last_odom
        while self.ended is None:
            if self._stop:
                self.ended = Restart("stop")
                return
            scan = self._next_scan()
            if scan is None:
                self.waitset.wait(self.poll_ns)
                self._take()
                continue
            self._take_odometry()                  # what came in while the last was processed
            yield from self._release_odometry(scan.t)
            self.odom_gap = (self.last_odom is None
                             or scan.t - self.last_odom.t > self.odom_timeout)
            self.counts["odom_gaps"] += int(self.odom_gap)
            self.counts["scans_processed"] += 1
            self.last_t = scan.t
            yield scan
            self._take()

    def _next_scan(self):
        """The next scan to process, dropping the stale ones; None when none is queued."""
        now = time.monotonic()
        while self.scans:
            if self.ended is not None:
                return None
            arrival, scan = self.scans.popleft()
            if scan.t < self.last_t - self.time_jump:
                self._time_reset()
                self.scans.appendleft((arrival, scan))
                return None
            if scan.t < self.last_t:
                self.counts["dropped_old"] += 1
                continue
            if self.scans and now - arrival > self.max_lag:
                self.counts["dropped_behind"] += 1
                continue
            return scan
        return None

    def _time_reset(self) -> None:
        """The source went back in time: forget the old epoch, end this run."""
        self.counts["time_resets"] += 1
        bound = self.last_t - self.time_jump
        self.held = collections.deque((e for e in self.held if e.t < bound), MAX_HELD)
        self.last_t, self.last_odom = -math.inf, None
        self.ended = Restart("time")

    def _release_odometry(self, t: float):
        """Hand on the held odometry stamped at or before ``t`` (older than the last: dropped)."""
        while self.held and self.held[0].t <= t:
            ev = self.held.popleft()
            if self.last_odom is not None and ev.t < self.last_odom.t:
                continue
            self.last_odom = ev
            yield ev

    # ------------------------------------------------------------------ intake
    def _take(self) -> None:
        """Move every sample the readers hold into the bounded queues (scans first: the
        odometry published before a scan is then taken with it)."""
        for sample in self.scan_reader.take(N=1000):
            if isinstance(sample, msgs.LaserScan):
                self._scan(sample)
        self._take_odometry()
        for sample in self.pose_reader.take(N=10):
            if isinstance(sample, msgs.PoseWithCovarianceStamped):
                self._initial_pose(sample)
        self._take_static()

    def _take_odometry(self) -> None:
        for sample in self.odom_reader.take(N=1000):
            for ev in self._odometry(sample):
                self.counts["odom_received"] += 1
                self.held.append(ev)

    def _scan(self, msg) -> None:
        self.counts["scans_received"] += 1
        try:
            ev = convert.scan_event(msg, convert.from_time(msg.header.stamp), "/scan",
                                    self.counts["scans_received"])
        except InputError:
            self.counts["rejected"] += 1
            return
        self.frame = self.frame or msg.header.frame_id
        self.scans.append((time.monotonic(), ev))
        if len(self.scans) > MAX_SCANS:
            self.scans.popleft()
            self.counts["dropped_behind"] += 1

    def _odometry(self, sample):
        if self.odom_from_tf:
            if not isinstance(sample, msgs.TFMessage):
                return
            for tf in sample.transforms:
                if (tf.header.frame_id.lstrip("/") == self.names["odom"]
                        and tf.child_frame_id.lstrip("/") == self.names["base_link"]):
                    pose = convert.transform_pose(tf.transform)
                    t = convert.from_time(tf.header.stamp)
                    if all(math.isfinite(v) for v in (t, *pose)):
                        yield OdometryEvent(t, pose)
                    else:
                        self.counts["rejected"] += 1
            return
        if isinstance(sample, msgs.Odometry):
            try:
                yield convert.odom_event(sample, convert.from_time(sample.header.stamp), "/odom",
                                         self.counts["odom_received"] + 1)
            except InputError:
                self.counts["rejected"] += 1

    def _initial_pose(self, msg) -> None:
        p, cov = msg.pose.pose, convert.covariance3(msg.pose.covariance)
        pose = (float(p.position.x), float(p.position.y), convert.yaw_of(p.orientation))
        frame = msg.header.frame_id.lstrip("/")
        ok = frame in ("", self.names["map"]) and np.isfinite(pose).all()
        if not ok or not (np.isfinite(cov).all() and np.all(np.linalg.eigvalsh(cov) > 0)):
            self.counts["rejected"] += 1
            return
        self.counts["initial_poses"] += 1
        self.ended = Restart("initialpose", pose, cov)

    def _take_static(self) -> None:
        for sample in self.static_reader.take(N=100):
            if isinstance(sample, msgs.TFMessage):
                for tf in sample.transforms:
                    pose = convert.transform_pose(tf.transform)
                    if all(math.isfinite(v) for v in pose):
                        self.static[tf.child_frame_id.lstrip("/")] = (
                            tf.header.frame_id.lstrip("/"), pose)

    def status(self) -> dict:
        """The counters, and whether the last scan had an odometry gap."""
        return {**self.counts, "odom_gap": self.odom_gap, "queued_scans": len(self.scans),
                "wall_time": time.time()}
