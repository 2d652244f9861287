"""lfcs.io.files.jsonfile: the nesting limit is checked before parsing, exactly."""

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.errors import InputError, LfcsError
from lfcs.io.files.jsonfile import check_depth, dump_json, load_json, loads_json, nesting_depth


def _depth(value) -> int:
    if isinstance(value, dict):
        return 1 + max(map(_depth, value.values()), default=0)
    if isinstance(value, list):
        return 1 + max(map(_depth, value), default=0)
    return 0


JSON = st.recursive(st.none() | st.integers() | st.text(alphabet='[]{}"\\ab,:', max_size=6),
                    lambda kids: st.lists(kids, max_size=3)
                    | st.dictionaries(st.text(alphabet='[]{}"\\a', max_size=3), kids, max_size=3),
                    max_leaves=40)


@settings(max_examples=200, deadline=None)
@given(JSON)
def test_nesting_depth_is_exact_whatever_the_strings_contain(value):
    text = json.dumps(value)
    assert nesting_depth(text) == _depth(value)


def test_deep_documents_are_refused_before_parsing(tmp_path):
    path = tmp_path / "deep.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(InputError, match="JSON nesting depth 100,000 exceeds the limit of 64"):
        load_json(path)
    assert loads_json("[" * 64 + "]" * 64) is not None
    with pytest.raises(InputError, match="LFCS_MAX_JSON_DEPTH"):
        check_depth(json.loads("[" * 65 + "]" * 65), path)


def test_non_finite_numbers_are_never_written():
    with pytest.raises(LfcsError, match="refusing to write a non-finite number"):
        dump_json({"x": float("inf")})
    assert dump_json({"x": 1.5}) == '{\n  "x": 1.5\n}\n'


JSON_OUT = st.recursive(st.none() | st.booleans() | st.integers()
                        | st.floats(allow_nan=False, allow_infinity=False)
                        | st.text(alphabet=st.sampled_from('ab"\\é\n\udcc3\udcbc\ud800'),
                                  max_size=4),
                        lambda kids: st.lists(kids, max_size=4)
                        | st.dictionaries(st.text(alphabet="ab\udcbc", max_size=2), kids,
                                          max_size=3),
                        max_leaves=30)


@settings(max_examples=200, deadline=None)
@given(JSON_OUT)
def test_streamed_json_is_the_dumped_text(tmp_path_factory, value):
    """write_json streams in batches (3 pieces here) the bytes of dump_json, surrogates too."""
    from lfcs.io.files import jsonfile

    path = tmp_path_factory.mktemp("w") / "out.json"
    old, jsonfile._WRITE_CHUNKS = jsonfile._WRITE_CHUNKS, 3
    try:
        jsonfile.write_json(path, value)
    finally:
        jsonfile._WRITE_CHUNKS = old
    assert path.read_bytes() == dump_json(value).encode("utf-8")


def test_streamed_json_refuses_non_finite_numbers_and_leaves_no_file(tmp_path):
    from lfcs.io.files.jsonfile import write_json

    with pytest.raises(LfcsError, match="refusing to write a non-finite number"):
        write_json(tmp_path / "out.json", {"x": [1.0] * 100_000 + [float("nan")]})
    assert list(tmp_path.iterdir()) == []
