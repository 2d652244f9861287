"""lfcs.io.recording.foxglove_proto, lfcs.kernels.scene and lfcs.io.recording.mcap_file: hand-written protobuf
bytes decode with Foxglove's own classes to the values written; the compiled scene geometry
equals its numpy reference; the lean MCAP writer's files pass the mcap reader's checks."""

import io
import math

import numpy as np
import pytest

pytest.importorskip("foxglove_schemas_protobuf")

from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms  # noqa: E402
from foxglove_schemas_protobuf.LaserScan_pb2 import LaserScan  # noqa: E402
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame  # noqa: E402
from foxglove_schemas_protobuf.PosesInFrame_pb2 import PosesInFrame  # noqa: E402
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate  # noqa: E402

from lfcs.features import ObservedLines  # noqa: E402
from lfcs.io.recording import foxglove_proto as fp  # noqa: E402
from lfcs.kernels import scene  # noqa: E402
from lfcs.noise import covariance_ellipse  # noqa: E402


def _yaw(q):
    return 2 * math.atan2(q.z, q.w)


def test_split_time_and_timestamp():
    assert fp.split_time(976052857.25) == (976052857, 250000000)
    assert fp.split_time(1.9999999999) == (2, 0)
    assert fp.split_time(-1.25) == (-2, 750000000)
    msg = PoseInFrame.FromString(fp.pose_in_frame(fp.timestamp(976052857, 123456789), "map",
                                                  fp.pose(1, 2, 0, 0)))
    assert (msg.timestamp.seconds, msg.timestamp.nanos) == (976052857, 123456789)


def test_laser_scan_and_poses_round_trip():
    ranges = np.array([1.0, np.nan, 3.5] + [2.0] * 200)     # > 127 doubles: two-byte length
    msg = LaserScan.FromString(fp.laser_scan(fp.timestamp(5, 0), "laser", -1.5, 1.5, ranges))
    assert msg.frame_id == "laser" and (msg.start_angle, msg.end_angle) == (-1.5, 1.5)
    np.testing.assert_array_equal(np.array(msg.ranges), ranges)
    assert msg.pose.orientation.w == 1.0 and msg.timestamp.seconds == 5
    msg = PoseInFrame.FromString(fp.pose_in_frame(fp.timestamp(0, 1), "map",
                                                  fp.pose(1.5, -2.0, 0.25, 2.5)))
    assert (msg.pose.position.x, msg.pose.position.y, msg.pose.position.z) == (1.5, -2.0, 0.25)
    assert _yaw(msg.pose.orientation) == pytest.approx(2.5)
    poses = np.array([[0, 1, 0.1], [2, 3, -3.0]])
    msg = PosesInFrame.FromString(fp.poses_in_frame(fp.timestamp(1, 0), "map", poses))
    assert [(p.position.x, p.position.y, round(_yaw(p.orientation), 12)) for p in msg.poses] \
        == [(0, 1, 0.1), (2, 3, -3.0)]


def test_frame_transforms_round_trip():
    msg = FrameTransforms.FromString(fp.frame_transforms(fp.timestamp(3, 0), [
        ("map", "odom", 1.0, 2.0, 0.0, 0.5), ("base_link", "laser", 0.1, 0.0, 2.0, -0.2)]))
    a, b = msg.transforms
    assert (a.parent_frame_id, a.child_frame_id, b.parent_frame_id, b.child_frame_id) == (
        "map", "odom", "base_link", "laser")
    assert (a.translation.x, a.translation.y, b.translation.z) == (1.0, 2.0, 2.0)
    assert _yaw(a.rotation) == pytest.approx(0.5) and _yaw(b.rotation) == pytest.approx(-0.2)


def test_scene_update_round_trip_and_kernel_encoding():
    pts = np.arange(12.0).reshape(4, 3)
    field = fp.points_field(5, pts)
    line = fp.line_primitive(fp.LINE_LIST, field, fp.color(1, 0, 0, 0.5), 0.05)
    tri = fp.triangle_primitive(fp.points_field(2, pts), fp.color(0, 1, 0), [0, 1, 2, 1, 2, 3])
    entity = fp.scene_entity(fp.timestamp(1, 0), "laser", "lines", lines=[line], triangles=[tri])
    msg = SceneUpdate.FromString(fp.scene_update([entity]))
    (e,) = msg.entities
    assert (e.frame_id, e.id, e.timestamp.seconds) == ("laser", "lines", 1)
    assert e.lines[0].type == fp.LINE_LIST and e.lines[0].thickness == 0.05
    assert [(p.x, p.y, p.z) for p in e.lines[0].points] == [tuple(r) for r in pts]
    assert (e.lines[0].color.r, e.lines[0].color.a) == (1.0, 0.5)
    assert list(e.triangles[0].indices) == [0, 1, 2, 1, 2, 3] and len(e.triangles[0].points) == 4


def _lines():
    cov = np.array([[[1e-4, 2e-5], [2e-5, 3e-5]], [[2e-4, -1e-5], [-1e-5, 1e-5]]])
    return ObservedLines([1.0, 2.0], [0.3, -2.0], cov, [10, 20], [[0.5, 1.5], [0.0, -2.0]],
                         [[0.9, -0.4], [1.3, -1.1]])


def test_band_mesh_is_the_band_of_observed_lines():
    lines = _lines()
    outer, inner = lines.band(2.0, 5)
    vertices, indices = scene.band_mesh(lines.rho, lines.alpha, lines.covariance, lines.start,
                                        lines.end, 5, 2.0)
    want = np.concatenate([np.vstack([outer[k], inner[k]]) for k in range(2)])
    np.testing.assert_allclose(vertices[:, :2], want, atol=1e-12)
    assert indices.shape == (2 * 6 * 4,) and indices.max() == 19
    # the band's half-width at the segment's ends is 2 sigma of the across-line position
    R = lines.covariance[0]
    v = np.array([-math.sin(0.3), math.cos(0.3)])
    s = lines.start[0] @ v
    assert np.linalg.norm(outer[0, 0] - inner[0, 0]) == pytest.approx(
        4 * math.sqrt(R[0, 0] - 2 * s * R[0, 1] + s * s * R[1, 1]))


def test_ellipse_ring_is_the_2_sigma_ellipse():
    cov = np.array([[0.04, 0.01], [0.01, 0.02]])
    ring = scene.ellipse_ring(cov[0, 0], cov[0, 1], cov[1, 1], 3.0, -1.0, 0.0, 2.0, 25)
    d = ring[:, :2] - [3.0, -1.0]
    np.testing.assert_allclose(np.einsum("ni,ij,nj->n", d, np.linalg.inv(cov), d), 4.0)
    np.testing.assert_allclose(ring[0], ring[-1], atol=1e-12)
    ref = covariance_ellipse(cov, 2.0, 400)          # the same curve: its extent along x, y
    np.testing.assert_allclose(np.ptp(d, axis=0), np.ptp(ref, axis=0), rtol=2e-2)


def test_match_segments_links_to_the_closest_point_of_the_face():
    lines = _lines()
    mstart, mend = np.array([[0.0, 5.0], [-1.0, -1.0]]), np.array([[4.0, 5.0], [-1.0, 1.0]])
    oi, mi = np.array([0, 1]), np.array([0, 1])
    ok = np.array([True, False])
    laser = np.array([1.0, 2.0, 0.5])
    good = scene.match_segments(lines.start, lines.end, oi, mi, ok, True, mstart, mend, laser,
                                2.0)
    bad = scene.match_segments(lines.start, lines.end, oi, mi, ok, False, mstart, mend, laser,
                               2.0)
    c, s = math.cos(0.5), math.sin(0.5)
    mid = 0.5 * (lines.start[0] + lines.end[0])
    mid = laser[:2] + [c * mid[0] - s * mid[1], s * mid[0] + c * mid[1]]
    np.testing.assert_allclose(good[:, :2], [[0, 5], [4, 5], mid, [mid[0], 5.0]])
    assert (good[:, 2] == 2.0).all() and bad.shape == (4, 3)
    np.testing.assert_allclose(bad[:2, :2], [[-1, -1], [-1, 1]])


def _reference(sec, nanos, pose, odom, align, truth, offset, z, cov, scan, lines, oi, mi, ok,
               lm_start, lm_end):
    """The eight messages of a scan built with foxglove_proto and the numpy geometry."""
    from lfcs.kernels.recording import _COLOURS
    from lfcs.localization.se2 import compose_pose, invert_pose

    stamp = fp.timestamp(sec, nanos)
    col = [fp.color(*c) for c in _COLOURS]
    corr = compose_pose(pose, invert_pose(odom))
    tf = fp.frame_transforms(stamp, [("map", "odom", corr[0], corr[1], 0.0, corr[2]),
                                     ("odom", "base_link", odom[0], odom[1], 0.0, odom[2])])
    pif = [fp.pose_in_frame(stamp, "map", fp.pose(p[0], p[1], 0.0, p[2]))
           for p in (pose, compose_pose(align, odom), truth)]
    valid = scan.valid()
    ls = fp.laser_scan(stamp, "laser", scan.angle_min, scan.angle_max,
                       np.where(valid, scan.ranges, np.nan))
    seg = np.zeros((2 * len(lines), 3))
    seg[0::2, :2], seg[1::2, :2] = lines.start, lines.end
    vert, idx = scene.band_mesh(lines.rho, lines.alpha, lines.covariance, lines.start, lines.end,
                                4, 2.0)
    lines_msg = fp.scene_update([fp.scene_entity(stamp, "laser", "lines", lines=[
        fp.line_primitive(2, fp.points_field(5, seg), col[0], 0.03)], triangles=[
        fp.triangle_primitive(fp.points_field(2, vert), col[1], idx)])])
    laser = np.array(compose_pose(pose, offset))
    prims = []
    for want, c in ((True, col[2]), (False, col[3])):
        pts = scene.match_segments(lines.start, lines.end, oi, mi, ok, want, lm_start, lm_end,
                                   laser, z)
        if len(pts):
            prims.append(fp.line_primitive(2, fp.points_field(5, pts), c, 0.06))
    matches = fp.scene_update([fp.scene_entity(stamp, "map", "matches", lines=prims)])
    ring = scene.ellipse_ring(cov[0, 0], cov[0, 1], cov[1, 1], pose[0], pose[1], 0.0, 2.0, 25)
    wedge = scene.heading_wedge(pose[0], pose[1], pose[2], 2.0 * math.sqrt(cov[2, 2]), 0.5)
    ell = fp.scene_update([fp.scene_entity(stamp, "map", "covariance", lines=[
        fp.line_primitive(0, fp.points_field(5, ring), col[4], 0.02),
        fp.line_primitive(2, fp.points_field(5, wedge), col[4], 0.02)])])
    return [tf, *pif, ls, lines_msg, matches, ell]


def test_compiled_scan_messages_equal_the_python_encoding():
    from lfcs.geometry import frozen_array
    from lfcs.kernels.recording import MESSAGES, scan_messages
    from lfcs.scans.scan import LaserScan as Scan

    rng = np.random.default_rng(4)
    ranges = rng.uniform(0.5, 9.0, 200)      # > 127 doubles: two-byte lengths
    ranges[[3, 50]] = np.nan, 95.0           # invalid: NaN, beyond range_max
    scan = Scan(ranges, -1.5, 3.0 / 199, range_min=0.1, range_max=80.0)
    lines = _lines()
    pose, odom, align = (1.0, 2.0, 0.3), (5.0, -1.0, 2.0), (0.5, 0.2, -0.1)
    truth, offset = (1.01, 1.99, 0.31), (0.1, 0.0, 0.05)
    cov = np.array([[4e-4, 1e-5, 0], [1e-5, 2e-4, 0], [0, 0, 1e-4]])
    oi, mi, ok = np.array([0, 1]), np.array([1, 0]), np.array([True, False])
    lm_start = frozen_array([[0.0, 5.0], [-1.0, -1.0]])   # read-only, as the recorder passes
    lm_end = frozen_array([[4.0, 5.0], [-1.0, 1.0]])
    buf, off = scan_messages(976052857, 123456789, np.array(pose), np.array(odom), True,
                             np.array(align), True, np.array(truth), True, np.array(offset), 2.0,
                             cov, True, scan.ranges, 0.1, 80.0, scan.angle_min, scan.angle_max,
                             lines.start, lines.end, lines.rho, lines.alpha, lines.covariance, 4,
                             oi, mi, ok, lm_start, lm_end, 25)
    want = _reference(976052857, 123456789, pose, odom, align, truth, offset, 2.0, cov, scan,
                      lines, oi, mi, ok, lm_start, lm_end)
    data = buf.tobytes()
    for i, topic in enumerate(MESSAGES):
        assert data[off[i]:off[i + 1]] == want[i], topic
    msg = LaserScan.FromString(data[off[4]:off[5]])
    np.testing.assert_array_equal(np.isnan(msg.ranges), ~scan.valid())


def test_mcap_file_reads_back_seeking_and_streaming():
    from mcap.reader import NonSeekingReader, SeekingReader

    from lfcs.io.recording.mcap_file import McapFile

    buf = io.BytesIO()
    f = McapFile(buf, chunk_size=300)           # several chunks
    sid = f.register_schema("x", "jsonschema", b"{}")
    a, b = f.register_channel("/a", "json", sid), f.register_channel("/b", "json", sid)
    for i in range(40):
        f.add(a if i % 3 else b, 10 * i + 5, b'{"i": %d}' % i)
    f.finish()
    assert len(f.chunk_indexes) > 3
    buf.seek(0)
    seeking = SeekingReader(buf, validate_crcs=True)
    summary = seeking.get_summary()
    assert summary.statistics.message_count == 40
    assert summary.statistics.channel_message_counts == {a: 26, b: 14}
    assert [m.log_time for _, _, m in seeking.iter_messages(topics=["/b"])] == \
        [10 * i + 5 for i in range(0, 40, 3)]
    buf.seek(0)
    assert [m.data for _, _, m in NonSeekingReader(buf, validate_crcs=True).iter_messages()] \
        == [b'{"i": %d}' % i for i in range(40)]


def test_empty_mcap_file_is_valid():
    from mcap.reader import SeekingReader

    from lfcs.io.recording.mcap_file import McapFile

    buf = io.BytesIO()
    McapFile(buf).finish()
    buf.seek(0)
    assert SeekingReader(buf, validate_crcs=True).get_summary().statistics.message_count == 0
