"""The lfcs JSON-lines log: round trips, streaming, bad lines, time order."""

from __future__ import annotations

import gzip
import json
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.errors import InputError
from lfcs.io.logs.jsonl_log import TimeOrder, event_record, read_jsonl_log, write_jsonl_log
from lfcs.plugins.manager import load_registries
from lfcs.scans.scan import LaserScan, OdometryEvent, ScanEvent
from lfcs.testing import check_log_reader


def sample_events():
    scan = LaserScan([1.0, np.nan, 0.0, np.inf, 2.5], -0.1, 0.05, 0.0, 8.0, 0.1, 1e-3)
    return [OdometryEvent(0.0, (1.0, 2.0, 0.3), (0.1, -0.2)),
            ScanEvent(0.1, scan, (1.0, 2.0, 0.3)),
            OdometryEvent(0.2, (1.1, 2.0, -3.1))]


def write_lines(path, records):
    path.write_text("".join(json.dumps(r) + "\n" for r in records), encoding="utf-8")
    return path


@pytest.mark.parametrize("name", ["log.jsonl", "log.jsonl.gz"])
def test_round_trip(tmp_path, name):
    path = tmp_path / name
    assert write_jsonl_log(path, sample_events()) == 3
    events = list(read_jsonl_log(path))
    assert [type(e).__name__ for e in events] == ["OdometryEvent", "ScanEvent", "OdometryEvent"]
    assert events[0].pose == (1.0, 2.0, 0.3) and events[0].twist == (0.1, -0.2)
    scan = events[1].scan
    # 0, inf and NaN are all invalid: written as null, read back as NaN (0 is kept)
    np.testing.assert_array_equal(scan.ranges, [1.0, np.nan, 0.0, np.nan, 2.5])
    assert (scan.angle_min, scan.angle_increment, scan.range_max, scan.time_increment) == \
        (-0.1, 0.05, 8.0, 1e-3)
    assert events[1].odom_pose == (1.0, 2.0, 0.3) and events[1].source_line == 2
    if name.endswith(".gz"):
        assert gzip.decompress(path.read_bytes()).count(b"\n") == 3


def test_written_format_is_the_documented_one(tmp_path):
    path = tmp_path / "log.jsonl"
    write_jsonl_log(path, sample_events())
    first, second, _ = (json.loads(line) for line in path.read_text().splitlines())
    assert first == {"type": "odom", "t": 0.0, "pose": [1.0, 2.0, 0.3], "twist": [0.1, -0.2]}
    assert second["type"] == "scan" and second["ranges"] == [1.0, None, 0.0, None, 2.5]
    assert set(second) == {"type", "t", "angle_min", "angle_increment", "range_min",
                           "range_max", "ranges", "time_increment", "odom_pose"}


def test_unbounded_range_max_is_null(tmp_path):
    path = tmp_path / "log.jsonl"
    write_jsonl_log(path, [ScanEvent(0.0, LaserScan([1.0], 0.0, 0.1))])
    assert json.loads(path.read_text())["range_max"] is None
    assert next(read_jsonl_log(path)).scan.range_max == math.inf


@settings(max_examples=40, deadline=None)
@given(st.lists(st.one_of(st.floats(0.001, 100.0), st.just(math.nan)), min_size=1, max_size=50),
       st.floats(-math.pi, math.pi - 1e-9), st.floats(1e-4, 0.1), st.floats(0, 1e6))
def test_round_trip_is_exact(tmp_path_factory, ranges, angle_min, inc, t):
    path = tmp_path_factory.mktemp("rt") / "log.jsonl"
    scan = LaserScan(ranges, angle_min, inc, 0.0, 200.0, t)
    write_jsonl_log(path, [ScanEvent(t, scan)])
    back = next(read_jsonl_log(path)).scan
    np.testing.assert_array_equal(back.ranges, scan.ranges)
    assert (back.angle_min, back.angle_increment, back.stamp) == (angle_min, inc, t)


def test_streams_lazily(tmp_path):
    path = write_lines(tmp_path / "log.jsonl", [event_record(e) for e in sample_events()])
    with path.open("a") as fh:
        fh.write('{"type": "odom", "t": 5.0, "pose": [0, 0,')  # truncated last line
    stream = read_jsonl_log(path)
    assert isinstance(next(stream), OdometryEvent)  # nothing read past line 1 yet
    with pytest.raises(InputError, match=r"line 4: invalid JSON.*truncated"):
        list(stream)


@pytest.mark.parametrize("record, needle", [
    ({"type": "odom", "t": 0.0, "pose": [0, 0]}, "line 1: odom.pose"),
    ({"type": "scan", "t": 0.0, "angle_min": 0, "angle_increment": 0.1, "range_min": 0,
      "range_max": 5, "ranges": ["x"]}, "line 1: scan.ranges[0]: Input should be a valid number"),
    ({"type": "odom", "t": 0.0, "pose": [0, 0, 0], "extra": 1}, "extra"),
    ({"type": "laser", "t": 0.0}, "line 1"),
])
def test_bad_records_name_the_line(tmp_path, record, needle):
    path = write_lines(tmp_path / "bad.jsonl", [record])
    with pytest.raises(InputError, match=re.escape(needle)) as info:
        list(read_jsonl_log(path))
    assert str(path) in str(info.value)


def test_nan_literal_is_rejected(tmp_path):
    path = tmp_path / "nan.jsonl"
    path.write_text('{"type": "scan", "t": 0, "angle_min": 0, "angle_increment": 0.1, '
                    '"range_min": 0, "range_max": 5, "ranges": [NaN]}\n')
    with pytest.raises(InputError, match="line 1: invalid JSON.*NaN"):
        list(read_jsonl_log(path))


def test_time_going_backwards(tmp_path):
    records = [{"type": "odom", "t": t, "pose": [0, 0, 0]} for t in (0.0, 1.0, 0.5, 2.0)]
    path = write_lines(tmp_path / "back.jsonl", records)
    with pytest.raises(InputError, match=r"line 3: timestamp 0.5 goes backwards"):
        list(read_jsonl_log(path))
    order = TimeOrder(path, "skip")
    assert [e.t for e in read_jsonl_log(path, order=order)] == [0.0, 1.0, 2.0]
    assert order.skipped == 1


def test_missing_and_corrupt_files(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        list(read_jsonl_log(tmp_path / "none.jsonl"))
    bad = tmp_path / "bad.jsonl.gz"
    bad.write_bytes(gzip.compress(b'{"type": "odom", "t": 0, "pose": [0, 0, 0]}\n' * 50)[:-20])
    with pytest.raises(InputError, match="truncated or corrupt"):
        list(read_jsonl_log(bad))


def test_reader_plugin_conforms_and_counts_skips(tmp_path):
    registry = load_registries().log_readers
    assert registry.for_suffix("run.jsonl.gz").name == "jsonl"
    path = tmp_path / "log.jsonl"
    write_jsonl_log(path, sample_events())
    reader = registry.create("jsonl")
    assert check_log_reader(reader, path) == {"scans": 1, "odometry": 2}
    records = [{"type": "odom", "t": t, "pose": [0, 0, 0]} for t in (0.0, 1.0, 0.5)]
    back = write_lines(tmp_path / "b.jsonl", records)
    skipping = registry.create("jsonl", {"on_backwards": "skip"})
    assert len(list(skipping.read(back))) == 2
    assert skipping.skipped == 1
    passing = registry.create("jsonl")  # default: the consumer (lfcs run) decides
    assert [e.t for e in passing.read(back)] == [0.0, 1.0, 0.5]
    assert passing.backwards == 1 and passing.skipped == 0
    with pytest.raises(InputError, match="goes backwards"):
        list(registry.create("jsonl", {"on_backwards": "error"}).read(back))


def test_lfcs_run_skips_and_counts_backwards_records(tmp_path, cli):
    from lfcs.io.maps.mapjson import write_map
    from lfcs.simulation.simple import room_map

    scan = LaserScan(np.full(181, 3.0), -math.pi / 2, math.pi / 180, 0.0, 30.0)
    events = [OdometryEvent(0.0, (2.0, 2.0, 0.0)), ScanEvent(0.5, scan),
              OdometryEvent(0.3, (2.0, 2.0, 0.0)), ScanEvent(1.0, scan)]
    write_jsonl_log(tmp_path / "log.jsonl", events)
    write_map(room_map(), tmp_path / "room.json")
    result = cli("run", "--map", tmp_path / "room.json", "--log", tmp_path / "log.jsonl",
                 "--out", tmp_path / "t.csv")
    assert result.code == 0, result
    assert "1 event(s) going back in time" in result.err + result.out
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"type": "odom", "t": 0, "pose": [0, 0, 0]}\n{"type": "odom", "t": 1, "pose": [0, 0')
    failed = cli("run", "--map", tmp_path / "room.json", "--log", bad, "--out", tmp_path / "u.csv")
    assert failed.code == 2 and "line 2: invalid JSON" in failed.err and "Traceback" not in failed.err
    assert not (tmp_path / "u.csv").exists()


def test_schema_published():
    from lfcs.io.schemas import SCHEMAS, schema_documents

    assert SCHEMAS["lfcs-log-record.v1.schema.json"] == "lfcs.io.logs.jsonl_log:LogRecordModel"
    doc = json.loads(schema_documents()["lfcs-log-record.v1.schema.json"])
    assert {"OdomRecord", "ScanRecord"} <= set(doc["$defs"])


def test_writer_leaves_no_partial_output(tmp_path):
    path = tmp_path / "out.jsonl"

    def events():
        yield sample_events()[0]
        raise RuntimeError("source failed")

    with pytest.raises(RuntimeError):
        write_jsonl_log(path, events())
    assert not path.exists() and list(tmp_path.iterdir()) == []
