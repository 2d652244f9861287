"""Scan counts for progress totals (:mod:`lfcs.io.logs.counting`)."""

import gzip

import pytest

from conftest import shared_file

from lfcs.io.logs.counting import count_scans
from lfcs.testing.contract import room_log


def test_carmen_plain_and_gzipped(tmp_path):
    log = room_log(tmp_path / "r.clf", scans=7)
    assert count_scans(log) == 7
    gz = tmp_path / "r.clf.gz"
    gz.write_bytes(gzip.compress(log.read_bytes()))
    assert count_scans(gz) == 7


def test_jsonl_counts_scan_records_only(tmp_path):
    p = tmp_path / "l.jsonl"
    p.write_text('{"type":"odom","t":0,"pose":[0,0,0]}\n{"type":"scan","t":0}\n'
                 '{"type": "scan","t":1}')  # no final newline
    assert count_scans(p) == 2


def test_unknown_or_unreadable_is_none(tmp_path):
    assert count_scans(tmp_path / "missing.clf") is None
    (tmp_path / "x.txt").write_text("FLASER 1 2\n")
    assert count_scans(tmp_path / "x.txt") is None
    (tmp_path / "bad.clf.gz").write_bytes(b"\x1f\x8b garbage")
    assert count_scans(tmp_path / "bad.clf.gz") is None


@pytest.mark.realdata
def test_the_shared_logs():
    assert count_scans(shared_file("logs/aces.clf.gz")) == 7374
    assert count_scans(shared_file("bags/aces.bag")) == 7374
