"""The lean MCAP chunk writer (lfcs.io.recording.mcap_file) and its compiled framing (kernels.recording)."""

import io
import struct

import numpy as np
import pytest

pytest.importorskip("mcap")
pytest.importorskip("zstandard")

from lfcs.io.recording.mcap_file import McapFile  # noqa: E402
from lfcs.kernels.recording import frame_messages  # noqa: E402


def test_frame_messages_writes_mcap_message_records():
    chunk, index = np.zeros(200, np.uint8), np.zeros((4, 3), np.int64)
    data = np.frombuffer(b"abcde", np.uint8)
    size, n = frame_messages(chunk, 3, index, 0, 2**40 + 7, np.array([4, 9, 300]), data,
                             np.array([0, 2, 2, 5]), False, np.frombuffer(b"{}", np.uint8), 2)
    want = b"".join(struct.pack("<BQHIQQ", 5, 22 + len(d), c, 0, 2**40 + 7, 2**40 + 7) + d
                    for c, d in ((4, b"ab"), (300, b"cde"), (2, b"{}")))
    assert (size, n) == (3 + len(want), 3)                  # the empty message skipped
    assert chunk[3:size].tobytes() == want
    assert index[:3].tolist() == [[4, 2**40 + 7, 3], [300, 2**40 + 7, 3 + 33],
                                  [2, 2**40 + 7, 3 + 33 + 34]]


def test_add_many_with_stats_and_a_message_larger_than_a_chunk_reads_back():
    from mcap.reader import NonSeekingReader, SeekingReader

    buf = io.BytesIO()
    f = McapFile(buf, chunk_size=1000)
    sid = f.register_schema("x", "jsonschema", b"{}")
    a, b, s = (f.register_channel(t, "json", sid) for t in ("/a", "/b", "/s"))
    big = bytes(range(256)) * 400                          # 100 kB: grows the chunk buffer
    want = []
    for i in range(30):
        pa, pb = b"A%d" % i, (big if i == 7 else b"")
        f.add_many(100 + i, [a, b], pa + pb, [0, len(pa), len(pa) + len(pb)], b"S%d" % i, s)
        want += [(a, pa)] + ([(b, pb)] if pb else []) + [(s, b"S%d" % i)]
    assert f.message_counts() == {a: 30, b: 1, s: 30}
    f.finish()
    buf.seek(0)
    summary = SeekingReader(buf, validate_crcs=True).get_summary()
    assert summary.statistics.channel_message_counts == {a: 30, b: 1, s: 30}
    buf.seek(0)
    got = [(m.channel_id, m.data) for _, _, m in
           SeekingReader(buf, validate_crcs=True).iter_messages(topics=["/b"])]
    assert got == [(b, big)]
    buf.seek(0)
    assert [(m.channel_id, m.data) for _, _, m in
            NonSeekingReader(buf, validate_crcs=True).iter_messages()] == want
