"""lfcs.io.foxglove_proto, lfcs.kernels.scene and lfcs.io.mcap_file: hand-written protobuf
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
from lfcs.io import foxglove_proto as fp  # noqa: E402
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
    assert scene.encode_points(0x2A, pts).tobytes() == field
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


def test_invalid_beams_become_nan():
    ranges = np.array([0.0, 0.5, np.inf, np.nan, 3.0, 90.0])
    got = scene.invalid_to_nan(ranges, 0.1, 80.0)
    from lfcs.scans.scan import LaserScan as Scan

    valid = Scan(ranges, -1.0, 0.4, range_min=0.1, range_max=80.0).valid()
    np.testing.assert_array_equal(np.isnan(got), ~valid)
    np.testing.assert_array_equal(got[valid], ranges[valid])


def test_mcap_file_reads_back_seeking_and_streaming():
    from mcap.reader import NonSeekingReader, SeekingReader

    from lfcs.io.mcap_file import McapFile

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

    from lfcs.io.mcap_file import McapFile

    buf = io.BytesIO()
    McapFile(buf).finish()
    buf.seek(0)
    assert SeekingReader(buf, validate_crcs=True).get_summary().statistics.message_count == 0
