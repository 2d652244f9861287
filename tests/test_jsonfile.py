"""lfcs.io.files.jsonfile: the nesting limit is checked before parsing, exactly; written
text is the encoder's, block arrays included."""

import json
import weakref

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


class _Block(list):
    """A list that can be referenced weakly (to see when the writer lets go of it)."""


class _Arrays:
    """Block arrays over whole lists, ``size`` values a block, each block made when asked."""

    def __init__(self, arrays: dict, size: int):
        self.arrays, self.size = arrays, size

    def array_blocks(self):
        for name, values in self.arrays.items():
            yield name, self._blocks(values)

    def _blocks(self, values):
        for start in range(0, len(values), self.size):
            yield _Block(values[start:start + self.size])


ARRAYS = st.dictionaries(st.text(alphabet="ab\udcbc", max_size=2),
                         st.lists(JSON_OUT, max_size=9), max_size=3)


@settings(max_examples=200, deadline=None)
@given(ARRAYS, st.integers(1, 4), JSON_OUT, st.booleans())
def test_block_arrays_are_written_as_their_whole_lists(tmp_path_factory, arrays, size, other,
                                                       nested):
    """Block arrays, at the top or inside an object in a list, are the text of the lists."""
    from lfcs.io.files.jsonfile import write_json

    def doc(cells):
        inner = {"per_cell": cells, "b": other}
        return {"a": other, "per_cell": cells, "others": [inner, other] if nested else []}

    path = tmp_path_factory.mktemp("w") / "out.json"
    write_json(path, doc(_Arrays(arrays, size)))
    expected = dump_json(doc(arrays))
    assert dump_json(doc(_Arrays(arrays, size))) == expected
    assert path.read_bytes() == expected.encode("utf-8")


def test_block_arrays_are_written_one_block_at_a_time(tmp_path):
    """The writer lets go of each block before it takes the one after next: the blocks
    are never gathered (a report's per-cell arrays are not held whole)."""
    from lfcs.io.files.jsonfile import write_json

    taken = []

    def blocks():
        for i in range(50):
            assert all(ref() is None for ref in taken[:-1]), "an earlier block is still held"
            block = _Block([float(i), [i, None]] * 500)
            taken.append(weakref.ref(block))
            yield block
            del block

    class Arrays:
        def array_blocks(self):
            yield "x", blocks()

    write_json(tmp_path / "out.json", {"per_cell": Arrays()})
    assert json.loads((tmp_path / "out.json").read_text())["per_cell"]["x"] == \
        [v for i in range(50) for v in [float(i), [i, None]] * 500]
    assert len(taken) == 50
