"""MCAP recordings of a localization run for Foxglove (``lfcs run --mcap``, ``simulate --mcap``).

One file, streamed while the run goes (memory bounded: one scan at a time,
plus at most :data:`PATH_POSES` poses per track for the paths), with the
Foxglove schemas in protobuf (bytes from :mod:`lfcs.io.recording.foxglove_proto`) and
the per-scan statistics in JSON.  Topics (:data:`TOPICS`): per scan

* ``/scan`` ``foxglove.LaserScan`` (frame ``laser``; the scan after the scan
  filters, what the extractor saw; invalid beams are NaN, "no return");
* ``/lines`` ``foxglove.SceneUpdate`` (``laser``): extracted segments and
  their 2σ bands;
* ``/matches`` ``foxglove.SceneUpdate`` (``map``): the matched map faces and
  a link from each observed segment's middle to its map face (green:
  accepted by the gate, red: rejected);
* ``/estimate/covariance`` ``foxglove.SceneUpdate`` (``map``): the 2σ
  position ellipse and the ±2σ heading wedge;
* ``/estimate``, ``/odometry``, ``/truth`` ``foxglove.PoseInFrame`` (``map``;
  odometry aligned by the first scan's ``map -> odom``; truth when known);
* ``/tf`` ``foxglove.FrameTransforms``: ``map -> odom`` (the correction,
  estimate (+) odometry⁻¹) and ``odom -> base_link`` (the odometry pose),
  REP-105;
* ``/stats`` JSON: extracted, matched, used, NIS, NIS per degree of freedom, lost;

once: ``/map`` (``foxglove.SceneUpdate``, the map's faces at the scanning
height), ``/tf_static`` (``base_link -> laser``: the sensor offset, at the
laser height) and ``/estimate/path``, ``/odometry/path``, ``/truth/path``
(``foxglove.PosesInFrame``, the whole track thinned to at most
:data:`PATH_POSES` poses), all stamped at the first scan.

Needs the optional extra ``lfcs[mcap]`` (``mcap``, ``zstandard``,
``foxglove-schemas-protobuf``, ``mcap-protobuf-support``); read back with
:mod:`lfcs.io.recording.mcap_reader`.
"""

from __future__ import annotations

import contextlib
import json
import math

import numpy as np

from lfcs.errors import ConfigError, LfcsError
from lfcs.features import ObservedLines
from lfcs.geometry import frozen_array
from lfcs.scans.scan import LaserScan
from lfcs.io.recording import foxglove_proto as fp
from lfcs.localization.se2 import compose_pose, invert_pose

__all__ = ["TOPICS", "PATH_POSES", "MISSING", "require_mcap", "McapRecorder", "mcap_recorder"]

MISSING = "--mcap needs the optional extra: pip install 'lfcs[mcap]'"
#: Most poses kept per track for the ``*/path`` topics.
PATH_POSES = 2000
#: topic -> schema name (``lfcs.ScanStats`` is JSON, the others Foxglove protobuf).
TOPICS = {"/map": "foxglove.SceneUpdate", "/tf_static": "foxglove.FrameTransforms",
          "/tf": "foxglove.FrameTransforms", "/scan": "foxglove.LaserScan",
          "/lines": "foxglove.SceneUpdate", "/matches": "foxglove.SceneUpdate",
          "/estimate/covariance": "foxglove.SceneUpdate", "/estimate": "foxglove.PoseInFrame",
          "/odometry": "foxglove.PoseInFrame", "/truth": "foxglove.PoseInFrame",
          "/stats": "lfcs.ScanStats", "/estimate/path": "foxglove.PosesInFrame",
          "/odometry/path": "foxglove.PosesInFrame", "/truth/path": "foxglove.PosesInFrame"}
STATS_SCHEMA = {
    "title": "lfcs.ScanStats", "type": "object",
    "description": "Per-scan statistics of an lfcs localization run",
    "properties": {
        "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"},
                                                       "nsec": {"type": "integer"}}},
        "extracted": {"type": "integer", "description": "lines extracted"},
        "matched": {"type": "integer", "description": "lines matched to the map"},
        "used": {"type": "integer", "description": "matched lines the gate accepted"},
        "nis": {"type": "number", "description": "normalized innovation squared"},
        "nis_per_dof": {"type": "number", "description": "NIS / (2 matched)"},
        "lost": {"type": "boolean", "description": "the track is not trusted (status is "
                                                   "not tracking)"},
        "status": {"type": "string", "enum": ["tracking", "unconfirmed", "lost"],
                   "description": "tracking; unconfirmed: before --global confirmed a pose; "
                                  "lost: the monitor lost the track"}}}

_MAP_COLOUR = fp.color(0.55, 0.6, 0.7)   # the others: lfcs.kernels.recording._COLOURS
_BAND_SAMPLES = 4
_NO_LINES = ObservedLines.empty()
_NO_SCAN = LaserScan(np.zeros(0), 0.0, 0.0)
_ZERO = np.zeros(3)

_NO_INDEX, _NO_FLAGS = np.zeros(0, np.int64), np.zeros(0, bool)
_ELLIPSE_SAMPLES = 25


def require_mcap() -> None:
    """Nothing, or a one-line :class:`ConfigError` naming the extra when it is missing."""
    try:
        import foxglove_schemas_protobuf  # noqa: F401
        import mcap.records  # noqa: F401
        import mcap_protobuf  # noqa: F401
        import zstandard  # noqa: F401
    except ImportError:
        raise ConfigError(None, MISSING) from None


def _schema_data(name: str) -> bytes:
    """Serialized ``FileDescriptorSet`` of ``foxglove.NAME`` and its dependencies."""
    import importlib

    from google.protobuf import descriptor_pb2

    short = name.split(".", 1)[1]
    cls = getattr(importlib.import_module(f"foxglove_schemas_protobuf.{short}_pb2"), short)
    files, seen, todo = descriptor_pb2.FileDescriptorSet(), set(), [cls.DESCRIPTOR.file]
    while todo:                          # dependencies first, each file once
        fd = todo.pop()
        if fd.name in seen:
            continue
        seen.add(fd.name)
        proto = descriptor_pb2.FileDescriptorProto()
        fd.CopyToProto(proto)
        files.file.insert(0, proto)
        todo.extend(fd.dependencies)
    return files.SerializeToString()


class _Track:
    """At most ``cap`` poses of a track: every ``stride``-th, the stride doubling when full."""

    def __init__(self, cap: int = PATH_POSES):
        self.cap, self.stride, self.seen, self.poses = cap, 1, 0, []

    def add(self, pose) -> None:
        if self.seen % self.stride == 0:
            self.poses.append(pose)
            if len(self.poses) >= self.cap:
                self.poses, self.stride = self.poses[::2], self.stride * 2
        self.seen += 1


class McapRecorder:
    """Writes one run into an open MCAP writer; :meth:`write` once per estimate.

    Parameters
    ----------
    writer : lfcs.io.recording.mcap_file.McapFile
        The open file (its stream is the caller's).
    linemap : LineMap
        The map the run localizes against (already cut at the height).
    sensor_offset : array_like, shape (3,)
        Laser pose on the robot (metres, radians).
    height : float, optional
        Laser height, metres: the ``z`` of ``laser`` and of the map lines.
    truth : bool
        Whether truth poses will be given (the ``/truth`` topics).
    """

    def __init__(self, writer, linemap, *, sensor_offset=(0.0, 0.0, 0.0), height=None,
                 truth: bool = False):
        self.writer, self.linemap = writer, linemap
        self.offset = tuple(float(v) for v in sensor_offset)
        self._offset = np.array(self.offset)
        self.z = 0.0 if height is None else float(height)
        self.channels, self.align, self.first_t, self.last_t = {}, None, None, None
        self.tracks = {"/estimate/path": _Track(), "/odometry/path": _Track()}
        if truth:
            self.tracks["/truth/path"] = _Track()
        schemas = {}
        for topic, name in TOPICS.items():
            if topic.startswith("/truth") and not truth:
                continue
            if name not in schemas:
                schemas[name] = self._register_schema(name)
            encoding = "json" if name == "lfcs.ScanStats" else "protobuf"
            self.channels[topic] = writer.register_channel(topic, encoding, schemas[name])
        self._scan_channels = np.array([self.channels.get(t, 0) for t in _wire().MESSAGES],
                                       np.int64)
        self._align = _ZERO

    def _register_schema(self, name: str) -> int:
        if name == "lfcs.ScanStats":
            return self.writer.register_schema(name, "jsonschema",
                                               json.dumps(STATS_SCHEMA).encode())
        return self.writer.register_schema(name, "protobuf", _schema_data(name))

    def _put(self, topic: str, ns: int, data: bytes) -> None:
        self.writer.add(self.channels[topic], ns, data)

    # --------------------------------------------------------------- per scan
    def write(self, est, truth=None) -> None:
        """Record one :class:`~lfcs.localization.records.Estimate` (with its ``detail``).

        ``truth``: the true pose ``(x, y, theta)`` at the scan, when known.
        """
        t = float(est.t)
        sec, nanos = fp.split_time(t)
        if sec < 0:
            raise LfcsError(f"t={t!r}: MCAP log times cannot be before 1970 (negative); "
                            "nothing written")
        ns = sec * 1_000_000_000 + nanos
        pose = (est.x, est.y, est.theta)
        if not (math.isfinite(est.x + est.y + est.theta + est.nis)
                and math.isfinite(float(est.cov.sum()))):
            raise LfcsError(f"t={t!r}: the pose estimate, its covariance or the NIS is not "
                            "finite; nothing written")
        detail = est.detail
        odom = None if detail is None else detail.odometry
        if self.first_t is None:
            self._start(fp.timestamp(sec, nanos), ns, pose, odom)
        self.last_t = (sec, nanos, ns)
        self._scan_messages(sec, nanos, ns, est, odom, truth)

    def _start(self, stamp, ns, pose, odom) -> None:
        self.first_t = (stamp, ns)
        self.align = compose_pose(pose, invert_pose(odom)) if odom is not None else None
        if self.align is not None:
            self._align = np.array(self.align, float)
        lm = self.linemap
        pts = np.empty((2 * len(lm), 3))
        pts[0::2, :2], pts[1::2, :2], pts[:, 2] = lm.start, lm.end, self.z
        entity = fp.scene_entity(stamp, "map", "map", lines=[
            fp.line_primitive(fp.LINE_LIST, fp.points_field(5, pts), _MAP_COLOUR, 0.04)])
        self._put("/map", ns, fp.scene_update([entity]))
        x, y, th = self.offset
        self._put("/tf_static", ns, fp.frame_transforms(stamp, [("base_link", "laser", x, y,
                                                                 self.z, th)]))

    def _scan_messages(self, sec, nanos, ns, est, odom, truth) -> None:
        """The eight per-scan messages, encoded by one compiled call
        (:func:`lfcs.kernels.recording.scan_messages`), and ``/stats``, framed
        into the chunk by another (:meth:`lfcs.io.recording.mcap_file.McapFile.add_many`)."""
        detail = est.detail
        pose = (est.x, est.y, est.theta)
        if detail is None:
            scan, lines, oi, mi, ok = _NO_SCAN, _NO_LINES, _NO_INDEX, _NO_INDEX, _NO_FLAGS
        else:
            scan, lines = detail.scan, detail.observed
            oi, mi, ok = detail.observed_index, detail.map_index, detail.accepted
        has_truth = truth is not None and "/truth" in self.channels
        lm, align = self.linemap, self.align
        buf, offsets = _wire().scan_messages(
            sec, nanos, np.array(pose), _ZERO if odom is None else np.array(odom),
            odom is not None, self._align, align is not None,
            np.array(truth, float) if has_truth else _ZERO, has_truth, self._offset, self.z,
            est.cov, detail is not None, scan.ranges, float(scan.range_min),
            float(scan.range_max), float(scan.angle_min), float(scan.angle_max), lines.start,
            lines.end, lines.rho, lines.alpha, lines.covariance, _BAND_SAMPLES, oi, mi, ok,
            frozen_array(lm.start), frozen_array(lm.end), _ELLIPSE_SAMPLES)
        self.writer.add_many(ns, self._scan_channels, buf, offsets, self._stats(sec, nanos, est),
                             self.channels["/stats"])
        self.tracks["/estimate/path"].add(pose)
        if odom is not None and align is not None:
            self.tracks["/odometry/path"].add(odom)      # in the map frame at finish
        if has_truth:
            self.tracks["/truth/path"].add(tuple(float(v) for v in truth))

    @staticmethod
    def _stats(sec, nanos, est) -> bytes:
        """The ``/stats`` JSON of one scan."""
        nis = float(est.nis)
        dof = 2 * est.n_matched
        text = (f'{{"timestamp":{{"sec":{sec},"nsec":{nanos}}},"extracted":{est.n_extracted},'
                f'"matched":{est.n_matched},"used":{est.n_used},"nis":{nis!r},'
                f'"nis_per_dof":{nis / dof if dof else 0.0!r},'
                f'"lost":{"true" if est.lost else "false"},'
                f'"status":"{getattr(est, "status", "lost" if est.lost else "tracking")}"}}')
        return text.encode()

    # ------------------------------------------------------------------ end
    def finish(self) -> dict:
        """Write the paths, stamped with the last scan's time (they hold the whole run, and
        log time never goes back in file order); returns the message count per topic."""
        if self.last_t is not None:
            sec, nanos, ns = self.last_t
            stamp = fp.timestamp(sec, nanos)
            for topic, track in self.tracks.items():
                poses = track.poses
                if topic == "/odometry/path":           # kept in the odometry frame
                    poses = [compose_pose(self.align, p) for p in poses]
                if poses:
                    self._put(topic, ns, fp.poses_in_frame(stamp, "map", np.asarray(poses)))
        counts = self.writer.message_counts()
        return {topic: counts.get(cid, 0) for topic, cid in self.channels.items()}


def _wire():
    """:mod:`lfcs.kernels.recording` (numba, imported on first use)."""
    global _KERNELS
    if _KERNELS is None:
        from lfcs.kernels import recording

        _KERNELS = recording
    return _KERNELS


_KERNELS = None


@contextlib.contextmanager
def mcap_recorder(path, linemap, **options):
    """Open ``path`` and yield a :class:`McapRecorder` (``options``: its keywords).

    The file is complete (summary, indexes) when the block ends without an
    error; on an error it is left incomplete -- write into a staged
    temporary (:meth:`lfcs.io.files.outputs.OutputGuard.staged`).
    """
    require_mcap()
    from lfcs import __version__
    from lfcs.io.recording.mcap_file import McapFile

    with open(path, "wb") as fh:
        writer = McapFile(fh, library=f"lfcs {__version__}")
        recorder = McapRecorder(writer, linemap, **options)
        yield recorder
        recorder.finish()
        writer.finish()
