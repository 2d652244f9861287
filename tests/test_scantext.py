"""The one-scan-per-line text reader (``scans-text``)."""

from __future__ import annotations

import gzip
import itertools

import numpy as np
import pytest
from conftest import shared_file

from lfcs.errors import InputError
from lfcs.io.logs.scantext import ScanTextReader, parse_scan_line, read_scans_text
from lfcs.plugins.manager import get_plugin_manager, load_registries

GOOD = ("# stamp angle_min angle_increment range_min range_max n ranges\n"
        "10.0 -1.5 0.5 0.1 5.0 4 1.0 0 2.5 6.0\n"
        "\n"
        "10.1 -1.5 0.5 0.1 5.0 4 1.1 1.2 1.3 1.4\n")


def _write(tmp_path, text, name="s.scans.txt", gz=False):
    path = tmp_path / (name + (".gz" if gz else ""))
    data = text.encode()
    path.write_bytes(gzip.compress(data) if gz else data)
    return path


@pytest.mark.parametrize("gz", [False, True])
def test_reads_plain_and_gzipped(tmp_path, gz):
    events = list(read_scans_text(_write(tmp_path, GOOD, gz=gz)))
    assert [e.t for e in events] == [10.0, 10.1]
    assert [e.source_line for e in events] == [2, 4]
    scan = events[0].scan
    np.testing.assert_array_equal(scan.ranges, [1.0, 0.0, 2.5, 6.0])
    assert (scan.angle_min, scan.angle_increment, scan.range_min, scan.range_max) == \
        (-1.5, 0.5, 0.1, 5.0)
    assert scan.stamp == 10.0
    # 0 is "no return" and 6.0 is beyond range_max: both masked
    np.testing.assert_array_equal(scan.valid(), [True, False, True, False])
    assert events[0].odom_pose is None


def test_gzip_detected_by_content_not_name(tmp_path):
    events = list(read_scans_text(_write(tmp_path, GOOD, name="plain.scans.txt", gz=True)))
    assert len(events) == 2


def test_streams_without_reading_everything(tmp_path):
    lines = "".join(f"{t}.0 0 0.1 0 10 3 1 1 1\n" for t in range(1000))
    path = _write(tmp_path, lines + "garbage\n")
    first = list(itertools.islice(read_scans_text(path), 3))  # bad tail not reached
    assert [e.t for e in first] == [0.0, 1.0, 2.0]


@pytest.mark.parametrize("bad_line, needle", [
    ("10.2 -1.5 0.5 0.1 5.0 4 1.0 2.0", "beam count says 4 ranges, line has 2"),
    ("10.2 -1.5 0.5 0.1 5.0 4 1.0 nan 1 1", "range 1 is 'nan'"),
    ("10.2 -1.5 0.5 0.1 5.0 4 1.0 inf 1 1", "range 1 is 'inf'"),
    ("10.2 -1.5 0.5 0.1 5.0 4 1.0 x 1 1", "range 'x' is not a number"),
    ("10.2 nan 0.5 0.1 5.0 4 1 1 1 1", "non-finite header"),
    ("10.2 -1.5 0.5", "expected at least 6 fields"),
    ("10.2 -1.5 0.5 0.1 5.0 four 1 1 1 1", "is not an integer"),
    ("10.2 -1.5 0.5 0.1 5.0 2 -1 1", "range 0 is negative"),
    ("10.2 -1.5 0.5 5.0 5.0 2 1 1", "bad range interval"),
    ("9.0 -1.5 0.5 0.1 5.0 2 1 1", "earlier than the previous"),
])
def test_bad_lines_name_file_and_line(tmp_path, bad_line, needle):
    path = _write(tmp_path, GOOD + bad_line + "\n")
    with pytest.raises(InputError) as info:
        list(read_scans_text(path))
    message = str(info.value)
    assert str(path) in message and "line 5" in message and needle in message, message


def test_truncated_gzip_is_an_input_error(tmp_path):
    path = tmp_path / "cut.scans.txt.gz"
    data = gzip.compress(GOOD.encode() * 50)
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match="truncated or corrupt gzip"):
        list(read_scans_text(path))


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        list(read_scans_text(tmp_path / "absent.scans.txt"))


def test_parse_scan_line_known_answer():
    stamp, scan = parse_scan_line("1.5 0 0.25 0 4 3 1 2 3")
    assert stamp == 1.5 and len(scan) == 3
    np.testing.assert_allclose(scan.bearings, [0.0, 0.25, 0.5])


def test_registered_by_suffix():
    registries = load_registries(get_plugin_manager())
    for name in ("a.scans.txt", "a.SCANS.TXT.GZ"):
        assert registries.log_readers.for_suffix(name).name == "scans-text"
    reader = registries.log_readers.create("scans-text")
    assert isinstance(reader, ScanTextReader)


@pytest.mark.realdata
def test_real_leg_tracker_file():
    path = shared_file("scans/leg-tracker-people.scans.txt.gz")
    events = list(ScanTextReader().read(path))
    assert len(events) == 1265
    assert all(len(e.scan) == 512 for e in events)
    stamps = np.array([e.t for e in events])
    assert np.all(np.diff(stamps) >= 0)
    assert 120 < stamps[-1] - stamps[0] < 130  # 126 s per the data README
    assert np.isclose(np.degrees(events[0].scan.angle_min), -90, atol=1e-3)
    assert events[0].scan.range_max == pytest.approx(5.6)
