"""``lfcs.io.files.textfile``: the one decoder of every text reader (issue 25).

Known answers for the message (line, byte, offset), line ends, byte-order
mark, gzip; a hypothesis property: whatever the bytes, the lines read back
are the file, or the error names the first byte that is not UTF-8 text (or a
NUL), with the line it is on.
"""

import gzip

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.errors import InputError
from lfcs.io.files.textfile import decode_text, open_text, read_text, valid_text
from lfcs.limits import LimitError


def lines_of(path):
    with open_text(path) as lines:
        return list(lines)


@pytest.mark.parametrize("data, line, byte, offset", [
    (b"t,x\n1,\xff\n", 2, 0xFF, 6),
    (b"\xfeabc", 1, 0xFE, 0),
    (b"a\r\nb\r\nc\x8a", 3, 0x8A, 7),           # CRLF line ends
    (b"a\rb\rc\xc0\xaf", 3, 0xC0, 5),            # lone CRs end lines too
    (b"ok \xed\xa0\x80\n", 1, 0xED, 3),          # an encoded surrogate
    (b"x\n\xe2\x82", 2, 0xE2, 2),                # cut inside a character
])
def test_not_utf8_names_line_byte_and_offset(tmp_path, data, line, byte, offset):
    path = tmp_path / "f.txt"
    path.write_bytes(data)
    expected = f"{path}: line {line}: not UTF-8 text (byte 0x{byte:02x} at offset {offset})"
    for read in (lines_of, read_text):
        with pytest.raises(InputError) as err:
            read(path)
        assert str(err.value) == expected


def test_nul_byte_is_binary_not_text(tmp_path):
    path = tmp_path / "f.csv"
    path.write_bytes(b"t,x\n0,1\n\x00\x01\x02")
    with pytest.raises(InputError, match=r"line 3: not text \(NUL byte at offset 8; a binary"):
        lines_of(path)
    path.write_bytes(b"a\x00\xff")  # the first of the two problems is named
    with pytest.raises(InputError, match="NUL byte at offset 1"):
        read_text(path)


def test_gzip_offsets_are_in_the_decompressed_stream(tmp_path):
    path = tmp_path / "log.clf.gz"
    path.write_bytes(gzip.compress(b"# one\n# two\n# thr\xffee\n"))
    with pytest.raises(InputError, match=r"line 3: not UTF-8 text \(byte 0xff at offset 17\)"):
        lines_of(path)


@pytest.mark.parametrize("damage", ["cut", "flip", "header", "trailing"])
def test_damaged_gzip_is_one_line_naming_the_line(tmp_path, damage):
    good = gzip.compress(b"".join(b"ODOM %d 0 0 0 0 0 %d host 0\n" % (k, k) for k in range(3000)))
    data = {"cut": good[: len(good) // 2], "flip": good[:40] + bytes([good[40] ^ 0xFF]) + good[41:],
            "header": good[:2] + b"\xff" * 8 + good[10:], "trailing": good + b"\x07garbage"}[damage]
    path = tmp_path / "log.clf.gz"
    path.write_bytes(data)
    with pytest.raises(InputError) as err:
        lines_of(path)
    message = str(err.value)
    assert message.startswith(f"{path}: line ") and "truncated or corrupt gzip data" in message
    assert "\n" not in message


def test_line_ends_bom_and_lone_cr_are_kept_as_open_newline_empty(tmp_path):
    path = tmp_path / "f.txt"
    path.write_bytes(b"\xef\xbb\xbft,x\r\n1,2\r3,4\n\n5,\xc3\xa9")
    assert lines_of(path) == ["t,x\r\n", "1,2\r", "3,4\n", "\n", "5,\u00e9"]
    with open(path, newline="", encoding="utf-8-sig") as fh:
        assert lines_of(path) == list(fh)
    assert read_text(path) == "t,x\r\n1,2\r3,4\n\n5,\u00e9"


def test_line_count_of_the_lines_returned(tmp_path):
    path = tmp_path / "f.txt"
    path.write_bytes(b"a\rb\nc\r\nd")
    with open_text(path) as lines:
        assert [(text, lines.line) for text in lines] == [
            ("a\r", 1), ("b\n", 2), ("c\r\n", 3), ("d", 4)]


def test_a_line_longer_than_the_limit_is_refused_before_it_is_read_whole(tmp_path, monkeypatch):
    monkeypatch.setenv("LFCS_MAX_LINE_BYTES", "1000")
    path = tmp_path / "big.jsonl.gz"
    path.write_bytes(gzip.compress(b"{}\n" + b"[" * 50_000))  # a one-line gzip bomb, in small
    with pytest.raises(LimitError, match=r"line 2\).*LFCS_MAX_LINE_BYTES"):
        lines_of(path)


def test_whole_file_reader_refuses_gzip_and_missing_files(tmp_path):
    path = tmp_path / "map.json"
    path.write_bytes(gzip.compress(b"{}"))
    with pytest.raises(InputError, match="gzip-compressed; decompress it first"):
        read_text(path)
    with pytest.raises(InputError, match="no such file"):
        read_text(tmp_path / "absent.json")
    with pytest.raises(InputError, match="no such file"):
        open_text(tmp_path / "absent.csv")
    with pytest.raises(InputError, match="is a directory"):
        open_text(tmp_path)


def test_valid_text_keeps_what_utf8_can_hold():
    assert valid_text("w\udcbclls") == "w\ufffdlls"             # an escaped byte
    assert valid_text("caf\udcc3\udca9") == "caf\u00e9"         # escaped bytes of UTF-8
    assert valid_text("x\ud800y\udcff") == "x\ufffdy\ufffd"     # a JSON "\ud800" too
    assert valid_text("plain \u2192") == "plain \u2192"


def _breaks(data: bytes) -> int:
    return data.count(b"\n") + data.count(b"\r") - data.count(b"\r\n")


PIECES = st.lists(st.sampled_from([b"a", b"1,2", b"\n", b"\r", b"\r\n", b"\xc3\xa9", b"\xff",
                                   b"\x00", b"\xe2\x82", b"\xed\xa0\x80", b"\xef\xbb\xbf"]),
                  max_size=30).map(b"".join)


@settings(max_examples=200, deadline=None)
@given(data=PIECES | st.binary(max_size=200), gz=st.booleans())
def test_lines_are_the_file_or_the_error_names_the_first_bad_byte(tmp_path_factory, data, gz):
    path = tmp_path_factory.mktemp("t") / "f.txt"
    path.write_bytes(gzip.compress(data) if gz else data)
    try:
        lines = lines_of(path)
    except InputError as err:
        message = str(err)
        if "gzip data" in message:  # plain bytes that start with the gzip magic
            assert not gz and data.startswith(b"\x1f\x8b")
            return
        offset = int(message.rsplit("offset ", 1)[1].split(")")[0].split(";")[0])
        line = int(message.split(": line ", 1)[1].split(":")[0])
        decode_text(data[:offset], None)                     # all before it is text
        assert b"\x00" not in data[:offset]
        assert line == 1 + _breaks(data[:offset])
        return
    text = "".join(lines)
    bom = data.startswith(b"\xef\xbb\xbf")
    assert text.encode() == (data[3:] if bom else data)
    assert all(t.endswith(("\n", "\r")) for t in lines[:-1])
