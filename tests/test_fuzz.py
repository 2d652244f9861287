"""Short fuzz run of the bad-input contract (the long run: ``scripts/fuzz.py --seed S --count N``).

Hypothesis draws fuzz cases (:mod:`lfcs.testing.fuzz`: every format, mutated,
hostile options, outputs aimed at inputs) and also builds JSON documents and
option values directly; every run must keep the contract of
:func:`lfcs.testing.contract.contract_violations`.
"""

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lfcs.testing.contract import check_contract, room_log, room_map
from lfcs.testing.fuzz import FORMATS, HOSTILE, make_case, mutate_bytes, run_case
from lfcs.testing.fuzz_bytes import make_byte_case, mutate_text

SETTINGS = settings(max_examples=12, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


@SETTINGS
@given(seed=st.integers(0, 2**31), index=st.integers(0, 10**6))
def test_fuzz_cases_keep_the_contract(tmp_path, seed, index):  # make_case empties the dir
    case = make_case(seed, index, tmp_path / "case")
    outcome, problems = run_case(case)
    assert not problems, (problems, case, outcome)


@settings(max_examples=50, deadline=None)
@given(fmt=st.sampled_from(FORMATS), data=st.binary(min_size=1, max_size=400),
       seed=st.integers(0, 1000))
def test_mutate_bytes_changes_only_what_it_says(fmt, data, seed):
    import random

    if fmt in ("segments", "map", "audit", "signoff"):
        data = json.dumps({"lines": [1, 2, {"a": [3.5]}]}).encode()
    if fmt.endswith(".gz"):
        import gzip

        data = gzip.compress(data, mtime=0)
    out, desc = mutate_bytes(data, random.Random(seed), fmt)
    assert isinstance(out, bytes)
    assert (out == data) == (desc == "none") or desc in ("number", "json", "gz-flip", "dup",
                                                         "delete", "token", "cut")


JSON = st.recursive(st.none() | st.booleans() | st.floats(allow_nan=False) | st.text(max_size=5)
                    | st.integers(), lambda kids: st.lists(kids, max_size=4)
                    | st.dictionaries(st.sampled_from(["lines", "segments", "start", "end",
                                                       "units", "format", "normal", "z",
                                                       "layer", "faces", "sigma"]), kids,
                                      max_size=5), max_leaves=30)


@SETTINGS
@given(doc=JSON)
def test_any_json_document_is_read_or_refused_in_one_line(tmp_path, doc):
    path = tmp_path / "doc.json"
    path.write_text(json.dumps(doc))
    for args in (["validate", path], ["render", path, "-o", tmp_path / "r.svg"],
                 ["convert", path, "-o", tmp_path / "m.json", "-q"]):
        check_contract(args, [path], [tmp_path / "r.svg", tmp_path / "m.json"])
        for out in (tmp_path / "r.svg", tmp_path / "m.json"):
            out.unlink(missing_ok=True)


@SETTINGS
@given(values=st.lists(st.sampled_from(HOSTILE) | st.floats().map(repr), min_size=4,
                       max_size=4))
def test_hostile_option_values(tmp_path_factory, values):
    tmp_path = tmp_path_factory.mktemp("hostile")  # a fresh directory per example
    m, log = room_map(tmp_path / "m.json"), room_log(tmp_path / "l.clf")
    res = check_contract(["audit", m, "--json", tmp_path / "a.json", "-q", "--resolution",
                          values[0], "--max-range", values[1], "--door-gap", values[2],
                          "--min-angle", values[3]], [m], [tmp_path / "a.json"])
    assert res.code in (0, 2)
    check_contract(["unevenness", log, "--json", tmp_path / "u.json", "-q", "--heights",
                    values[0]], [log], [tmp_path / "u.json"])


#: Cases the long run found (seed, index), fixed since; kept as regressions.
FOUND = [(14, 5129),  # INSERT of a block without a BLOCK entity: AttributeError in ezdxf
         (14, 5944),  # layer config sigma = 1e308: inf covariance, ValueError writing JSON
         (14, 6408),  # entity type mangled to "LInanNE": DXFAttributeError reading its layer
         (14, 1978),  # export-grid --resolution 5e-324: OverflowError sizing the grid
         (14, 4648)]  # audit --door-gap -0: the dilated walls are lines, not polygons


def test_cases_found_by_the_long_run(tmp_path):
    for seed, index in FOUND:
        case = make_case(seed, index, tmp_path / "case")
        outcome, problems = run_case(case)
        assert not problems, (seed, index, problems, outcome)


@pytest.fixture(scope="module")
def byte_workdir(tmp_path_factory):
    """Where byte-level cases share their valid inputs (written once)."""
    return tmp_path_factory.mktemp("bytes")


@SETTINGS
@given(seed=st.integers(0, 2**31), index=st.integers(0, 10**6))
def test_byte_level_cases_keep_the_contract(byte_workdir, seed, index):
    case = make_byte_case(seed, index, byte_workdir)
    outcome, problems = run_case(case)
    assert not problems, (problems, case, outcome)


@settings(max_examples=100, deadline=None)
@given(text=st.text(st.characters(min_codepoint=9, max_codepoint=126), min_size=1, max_size=300),
       seed=st.integers(0, 10**6), gz=st.booleans())
def test_byte_mutations_damage_the_text(text, seed, gz):
    """On ASCII text (every seed file is) the UTF-8, NUL and cut mutations leave no text."""
    import gzip
    import random

    data = text.encode()
    raw = gzip.compress(data, mtime=0) if gz else data
    out, desc = mutate_text(raw, random.Random(seed), gzipped=gz)
    assert isinstance(out, bytes) and desc
    if desc.removeprefix("gz+") in ("utf8", "nul", "cut-char"):
        inner = gzip.decompress(out) if desc.startswith("gz+") else out
        assert b"\x00" in inner or not _is_utf8(inner)


def _is_utf8(data: bytes) -> bool:
    try:
        data.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


#: Byte-level cases (seed, index) the long run found on the code before issue 25, fixed since
#: (``scripts/fuzz.py --bytes --seed 25 --count 1000``: 96 violations, these their kinds).
FOUND_BYTES = [(25, 17),    # a cut UTF-8 character in a trajectory CSV: evaluate, exit 70
               (25, 12),    # the same for fit-motion --poses
               (25, 253),   # binary bytes in a truth CSV: build-map --poses, exit 70
               (25, 236),   # a byte >= 0x80 in a trajectory: report --trajectory, exit 70
               (25, 296),   # a cut character in run --truth's CSV, exit 70
               (25, 288),   # a truth x of -1e308: fit-motion 103 s, then KeyError (exit 70)
               (25, 937)]   # split_distance 1.2e29 in --config: fit-motion 90 s (L-BFGS-B)


def test_byte_cases_found_by_the_long_run(byte_workdir):
    for seed, index in FOUND_BYTES:
        case = make_byte_case(seed, index, byte_workdir)
        outcome, problems = run_case(case)
        assert not problems, (seed, index, problems, outcome)
