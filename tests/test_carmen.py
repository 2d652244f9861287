"""Streaming CARMEN reader: grammar, gzip, field of view, errors, the intel log."""

import gzip
import math

import numpy as np
import pytest
from conftest import shared_file

from lfcs.errors import InputError
from lfcs.io.logs.carmen import CarmenReader, iter_carmen
from lfcs.scans.scan import OdometryEvent, ScanEvent


def flaser(ranges, pose=(1.0, 2.0, 0.5), odom=(1.1, 2.1, 0.6), t=100.25):
    r = " ".join(f"{v:.3f}" for v in ranges)
    return (f"FLASER {len(ranges)} {r} {pose[0]} {pose[1]} {pose[2]} {odom[0]} {odom[1]} {odom[2]} "
            f"{t} host {t + 0.01}\n")


ODOM = "ODOM 0.5 0.25 -0.1 0.3 0.05 0 99.5 host 99.51\n"
ROBOTLASER = ("ROBOTLASER1 0 -1.0 2.0 0.5 30.0 0.01 0 5 1.0 1.5 2.0 2.5 3.0 0 "
              "0.1 0.2 0.3 4.0 5.0 0.7 0.2 0.01 0.5 0.5 0.0 101.5 host 101.6\n")
LOG = "# a comment\nPARAM robot_width 0.5\n" + ODOM + flaser([1.0, 2.0, 3.0, 4.0, 5.0]) + \
    "\nSYNC 1\n" + ROBOTLASER


def write(tmp_path, text, name="log.clf", compress=False):
    path = tmp_path / name
    if compress:
        with gzip.open(path, "wt") as fh:
            fh.write(text)
    else:
        path.write_text(text)
    return path


def check_events(events):
    odom, scan, robot = events
    assert isinstance(odom, OdometryEvent) and odom.t == 99.5
    assert odom.pose == (0.5, 0.25, -0.1) and odom.twist == (0.3, 0.05)
    assert isinstance(scan, ScanEvent) and scan.t == 100.25 and scan.odom_pose == (1.1, 2.1, 0.6)
    assert scan.source_line == 4
    np.testing.assert_allclose(scan.scan.ranges, [1, 2, 3, 4, 5])
    assert scan.scan.angle_min == pytest.approx(-math.pi / 2)
    assert scan.scan.angle_max == pytest.approx(math.pi / 2)  # n beams span [-pi/2, pi/2]
    assert isinstance(robot, ScanEvent) and robot.t == 101.5 and robot.odom_pose == (4.0, 5.0, 0.7)
    assert robot.scan.angle_min == -1.0 and robot.scan.angle_increment == 0.5
    assert robot.scan.range_max == 30.0 and len(robot.scan) == 5


@pytest.mark.parametrize("compress", [False, True], ids=["plain", "gzip"])
def test_grammar_plain_and_gzipped(tmp_path, compress):
    path = write(tmp_path, LOG, "log.clf.gz" if compress else "log.clf", compress)
    reader = CarmenReader()
    check_events(list(reader.read(path)))
    assert reader.counts["FLASER"] == 1 and reader.counts["ODOM"] == 1
    assert reader.counts["comment"] == 1 and reader.counts["PARAM"] == 1
    assert reader.counts["SYNC"] == 1 and reader.counts["blank"] == 1


def test_gzip_detected_by_content_not_name(tmp_path):
    check_events(list(iter_carmen(write(tmp_path, LOG, "log.clf", compress=True))))


def test_user_field_of_view(tmp_path):
    path = write(tmp_path, flaser(np.ones(361)))
    (event,) = iter_carmen(path, fov=math.radians(270))
    assert event.scan.angle_min == pytest.approx(-math.radians(135))
    assert event.scan.angle_increment == pytest.approx(math.radians(270) / 360)
    with pytest.raises(ValueError):
        CarmenReader(fov=-1.0)


def test_streams_before_reading_the_whole_file(tmp_path):
    path = write(tmp_path, ODOM + flaser([1, 2, 3]) + "FLASER 3 1.0 2.0\n")
    events = iter_carmen(path)
    assert isinstance(next(events), OdometryEvent)  # yielded before the bad line is read
    assert isinstance(next(events), ScanEvent)
    with pytest.raises(InputError, match="line 3: FLASER truncated"):
        next(events)


@pytest.mark.parametrize("text, needle", [
    (flaser([1, 2, 3])[:-20] + "\n", "line 1: FLASER truncated"),
    ("FLASER x 1 2\n", "bad beam count"),
    (flaser([1.0, 2.0, 3.0]).replace("2.000", "2.x0"), "'2.x0' is not a number"),
    (flaser([1.0, 2.0, 3.0]).replace("2.000", "nan"), "range 2 is NaN"),
    ("ODOM 1 2 3\n", "line 1: ODOM truncated"),
    ("ROBOTLASER1 0 -1 2 0.5 30 0.01 0 5 1 2\n", "ROBOTLASER1"),
])
def test_malformed_lines_name_the_line(tmp_path, text, needle):
    path = write(tmp_path, ODOM + text.replace("line 1", "line 2"))
    with pytest.raises(InputError) as err:
        list(iter_carmen(path))
    assert str(path) in str(err.value) and needle.replace("line 1", "line 2") in str(err.value)


def test_missing_and_truncated_gzip(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        list(iter_carmen(tmp_path / "absent.clf"))
    data = gzip.compress((ODOM * 200).encode())
    cut = tmp_path / "cut.clf.gz"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match="truncated or corrupt"):
        list(iter_carmen(cut))


def test_infinite_ranges_are_kept_as_invalid_beams(tmp_path):
    path = write(tmp_path, flaser([1.0, 2.0, 3.0]).replace("2.000", "inf"))
    (event,) = iter_carmen(path)
    assert event.scan.invalid_count() == 1


def test_registered_by_suffix_with_fov_param():
    from lfcs.plugins.manager import get_plugin_manager, load_registries

    registry = load_registries(get_plugin_manager()).log_readers
    for name in ("a.clf", "a.CLF.gz", "b.log", "b.log.gz"):
        assert registry.for_suffix(name).name == "carmen"
    reader = registry.create("carmen", {"fov_deg": 270})
    assert reader.fov == pytest.approx(math.radians(270))
    from lfcs.errors import ConfigError

    with pytest.raises(ConfigError):
        registry.create("carmen", {"fov": 270})


@pytest.mark.realdata
def test_intel_log_head():
    path = shared_file("logs/intel.clf.gz")
    reader = CarmenReader()
    scans = []
    for event in reader.read(path):
        if isinstance(event, ScanEvent):
            scans.append(event)
            if len(scans) == 200:
                break
    first = scans[0].scan
    assert len(first) == 180 and first.angle_min == pytest.approx(-math.pi / 2)
    # pi/179 against the header (the bag stores float32 angles)
    assert first.angle_increment == pytest.approx(0.017550798, abs=2e-9)
    assert all(s.odom_pose is not None for s in scans)
    assert np.all(np.diff([s.t for s in scans]) > 0)
    assert reader.counts["ODOM"] > 0 and reader.counts["comment"] == 3
