"""Issue 25 regressions: bytes that are not text, damaged relations, a fit that cannot hang.

Through the CLI, in-process (:func:`lfcs.testing.contract.check_contract`): exit
2, one line ``lfcs: error: FILE: ...`` naming the file (and the line, the byte
and its offset), inputs unchanged, no output; no time limit but the hang guard of
:func:`~lfcs.testing.contract.check_contract` (the CPU seconds of the fits that once ran
for minutes: ``benchmarks/bench_bad_input.py``).  Before: ``lfcs: internal error:
UnicodeDecodeError`` (exit 70) for a trajectory or truth CSV with a ``\\xff``, ``TypeError
... NoneType.__format__`` for relations with huge values, ``fit-motion`` past 60 s on a
damaged truth.
"""

import json
import math
from pathlib import Path

import pytest

from lfcs.testing.contract import check_contract
from lfcs.testing.fuzz_bytes import write_base

ROOT = Path(__file__).resolve().parents[1]
WALK, WALK_TRUTH = ROOT / "maps" / "office-walk.jsonl.gz", ROOT / "maps" / "office-walk-truth.csv"


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """A 6 s walk in a room: walk.jsonl, truth.csv, traj.csv, walk.relations, room-map.json."""
    return write_base(tmp_path_factory.mktemp("bytes") / "base")


def refused(args, inputs, needle, outputs=()):
    res = check_contract(args, inputs, outputs, expect=2)
    assert needle in res.err, res
    return res


def damaged(path: Path, dest: Path, line: int, column: int, bad: bytes):
    """``path`` copied to ``dest`` with ``bad`` put at ``column`` of line ``line`` (from 1);
    returns the byte offset of ``bad``."""
    data = path.read_bytes()
    offset = sum(len(x) for x in data.splitlines(keepends=True)[:line - 1]) + column
    dest.write_bytes(data[:offset] + bad + data[offset:])
    return offset


def _commands(base, role, src, out):
    o = out
    return {
        "trajectory": [["evaluate", src, "--truth", base / "truth.csv", "--json", o / "e.json"],
                       ["evaluate", src, "--relations", base / "walk.relations"]],
        "truth": [["evaluate", base / "traj.csv", "--truth", src],
                  ["fit-motion", base / "walk.jsonl", "--poses", src, "-o", o / "f.toml"],
                  ["run", "--map", base / "room-map.json", "--log", base / "walk.jsonl",
                   "--initial-pose", "2,2,0.1", "--truth", src, "--out", o / "t.csv", "--mcap",
                   o / "t.mcap", "-q"]],
        "relations": [["evaluate", base / "traj.csv", "--relations", src, "--json",
                       o / "e.json"]],
    }[role]


SOURCES = {"trajectory": "traj.csv", "truth": "truth.csv", "relations": "walk.relations"}


@pytest.mark.parametrize("bad", [b"\xff", b"\x8a", b"\xe9", b"\xc0\xaf", b"\xed\xa0\x80",
                                 b"\xe2\x82"], ids=lambda b: b.hex())
@pytest.mark.parametrize("role", sorted(SOURCES))
def test_invalid_utf8_in_trajectory_truth_or_relations(base, tmp_path, role, bad):
    src = tmp_path / f"bad-{SOURCES[role]}"
    offset = damaged(base / SOURCES[role], src, line=3, column=2, bad=bad)
    for args in _commands(base, role, src, tmp_path):
        refused(args, [base, src], f"lfcs: error: {src}: line 3: not UTF-8 text (byte "
                                   f"0x{bad[0]:02x} at offset {offset})",
                outputs=[tmp_path / n for n in ("e.json", "f.toml", "t.csv", "t.mcap")])


@pytest.mark.parametrize("garbage", [b"\x00", b"\x00\x01\x02\xff\xfe" * 40, bytes(range(256))],
                         ids=["nul", "binary", "all-bytes"])
@pytest.mark.parametrize("role", sorted(SOURCES))
def test_binary_bytes_in_trajectory_truth_or_relations(base, tmp_path, role, garbage):
    src = tmp_path / f"bin-{SOURCES[role]}"
    damaged(base / SOURCES[role], src, line=2, column=0, bad=garbage)
    needle = "not text (NUL byte" if garbage[0] == 0 else "not UTF-8 text (byte 0x"
    for args in _commands(base, role, src, tmp_path):
        refused(args, [base, src], f"{src}: line 2: {needle}")
    src.write_bytes(garbage)  # the whole file
    for args in _commands(base, role, src, tmp_path):
        check_contract(args, [base, src], [], expect=2)


def test_the_bundled_walk_with_a_damaged_truth_is_refused(tmp_path):
    """The issue's reproduction: ``fit-motion walk.jsonl --poses truth.csv``, truth damaged."""
    bad = tmp_path / "truth.csv"
    offset = damaged(WALK_TRUTH, bad, line=14, column=5, bad=b"\xff")
    refused(["fit-motion", WALK, "--poses", bad], [WALK, bad],
            f"{bad}: line 14: not UTF-8 text (byte 0xff at offset {offset})")


def _truth_rows(path):
    lines = path.read_text().splitlines()
    return lines[0], [line.split(",") for line in lines[1:]]


@pytest.mark.parametrize("case, needle", [
    ("one pose", "only 0 consecutive known-pose pairs (need 10)"),
    ("identical poses", "all 420 known poses are the same pose (1, 2, 0): nothing to fit"),
    ("far stamps", "no pose matches a scan of the log"),
    ("far coordinate", "the pose at t=10.0 is more than 1e+07 m from the origin"),
    ("unsorted", "times go backwards"),
    ("nan", "line 52: x 'nan' is not a finite number"),
])
def test_degenerate_or_damaged_poses_give_one_line(tmp_path, case, needle):
    header, rows = _truth_rows(WALK_TRUTH)
    if case == "one pose":
        rows = rows[:1]
    elif case == "identical poses":
        rows = [[t, "1", "2", "0"] for t, *_ in rows]
    elif case == "far stamps":
        rows = [[repr(float(t) + 1e6), *rest] for t, *rest in rows]
    elif case == "far coordinate":
        rows[50][1] = "1e300"
    elif case == "unsorted":
        rows[50][0] = "1e9"
    else:
        rows[50][1] = "nan"
    bad = tmp_path / "truth.csv"
    bad.write_text("\n".join([header] + [",".join(r) for r in rows]) + "\n")
    refused(["fit-motion", WALK, "--poses", bad], [WALK, bad], f"{bad}: {needle}")


def wild_truth(path):
    """The bundled walk's truth with the x of pose 200 put 1e6 m away."""
    header, rows = _truth_rows(WALK_TRUTH)
    rows[200][1] = "1e6"
    path.write_text("\n".join([header] + [",".join(r) for r in rows]) + "\n")
    return path


def test_a_wild_but_finite_pose_still_fits(tmp_path):
    """A known pose 1e6 m away (within the 1e7 m bound): the fit ends (its iterations capped)
    with exit 0."""
    bad = wild_truth(tmp_path / "truth.csv")
    res = check_contract(["fit-motion", WALK, "--poses", bad], [WALK, bad], [], expect=0)
    assert "[motion.params]" in res.out


FIELDS = ("t1", "t2", "x", "y", "z", "roll", "pitch", "yaw")


@pytest.mark.parametrize("value, needle", [("x1", "is not a number"), ("nan", "is not finite"),
                                           ("inf", "is not finite"), ("1e400", "is not finite"),
                                           ("", "expected 8 fields")])
@pytest.mark.parametrize("field", FIELDS)
def test_every_field_of_a_relation_missing_or_not_a_finite_number(base, tmp_path, field, value,
                                                                 needle):
    lines = (base / "walk.relations").read_text().splitlines()
    fields = lines[4].split()
    fields[FIELDS.index(field)] = value
    lines[4] = " ".join(f for f in fields if f)
    rel = tmp_path / "bad.relations"
    rel.write_text("\n".join(lines) + "\n")
    expected = (f"{rel}: line 5: expected 8 fields (t1 t2 x y z roll pitch yaw), got 7"
                if not value else f"{rel}: line 5: {field} {value!r} {needle}")
    refused(["evaluate", base / "traj.csv", "--relations", rel, "--json", tmp_path / "e.json"],
            [base, rel], expected, outputs=[tmp_path / "e.json"])


@pytest.mark.parametrize("field", ["x", "y", "z"])
def test_relation_translations_of_1e200_are_refused_not_formatted_as_none(base, tmp_path, field):
    """Before: the errors overflowed to inf, the summary held None and printing it crashed."""
    lines = (base / "walk.relations").read_text().splitlines()
    fields = lines[2].split()
    fields[FIELDS.index(field)] = "1e200"
    lines[2] = " ".join(fields)
    rel = tmp_path / "bad.relations"
    rel.write_text("\n".join(lines) + "\n")
    refused(["evaluate", base / "traj.csv", "--relations", rel], [base, rel],
            f"{rel}: line 3: {field} 1e+200 m is more than 1e+07 m")


def test_summary_prints_n_a_for_a_score_left_out():
    from lfcs.cli.evaluate import _num

    assert _num(None, ".4f") == "n/a" and _num(0.25, ".3f") == "0.250"


@pytest.mark.parametrize("rows, needle", [
    (["1.0,2.0,3.0"], "line 2: 3 values, the header has 4 columns"),
    (["0,1", "2,3"], "line 2: 2 values, the header has 4 columns"),   # reshaped to 1 row before
    (["0,1,2,3", "1,1,2,x"], "line 3: theta 'x' is not a finite number"),
    (["0,1,2," + "9" * 200_000], "line 2: not CSV (field larger than field limit"),
])
def test_trajectory_rows_are_checked_line_by_line(base, tmp_path, rows, needle):
    traj = tmp_path / "t.csv"
    traj.write_text("t,x,y,theta\n" + "\n".join(rows) + "\n")
    refused(["evaluate", traj, "--truth", base / "truth.csv"], [base, traj], f"{traj}: {needle}")


@pytest.mark.parametrize("header, row, needle", [
    ("t,x,y,theta,x", "0,1,2,3,4", "line 1: column 'x' appears twice"),
    ("t,x,y,theta,lost", "0,1,2,3,nan", "line 3: lost 'nan' is not a finite number"),
    ("t,x,y,theta,n_matched", "0,1,2,3,1.5", "line 3: n_matched 1.5 is not a whole number"),
])
def test_trajectory_header_and_count_columns(base, tmp_path, header, row, needle):
    traj = tmp_path / "t.csv"
    traj.write_text(f"{header}\n\n{row}\n")   # a blank line is skipped
    refused(["evaluate", traj, "--truth", base / "truth.csv"], [base, traj], f"{traj}: {needle}")


def test_a_gzipped_trajectory_and_crlf_line_ends_are_read(base, tmp_path):
    import gzip

    traj = tmp_path / "t.csv"
    traj.write_bytes(gzip.compress((base / "traj.csv").read_bytes().replace(b"\n", b"\r\n")))
    res = check_contract(["evaluate", traj, "--truth", base / "truth.csv"], [base, traj], [],
                         expect=0)
    assert "30 scans" in res.out


def test_a_log_of_garbage_without_scans_is_refused_by_run(base, tmp_path):
    log = tmp_path / "g.clf"
    log.write_bytes(b"\x10")
    refused(["run", "--map", base / "room-map.json", "--log", log, "--out", tmp_path / "t.csv"],
            [base, log], f"{log}: contains no laser scans", outputs=[tmp_path / "t.csv"])


def test_text_no_utf8_file_can_hold_is_written_as_replacement_characters(base, tmp_path):
    """A JSON input's lone surrogate ``\\ud800`` (a layer name) and a file name with a byte
    that is not UTF-8 crashed the UTF-8 JSON writers (exit 70)."""
    import os

    plan = tmp_path / "plan.json"
    segs = [{"start": a, "end": b, "layer": "w\\ud800lls"} for a, b in
            (([0, 0], [6, 0]), ([6, 0], [6, 4]), ([6, 4], [0, 4]), ([0, 4], [0, 0]))]
    plan.write_text(json.dumps({"units": "m", "segments": segs}).replace("\\\\", "\\"))
    out = tmp_path / "m.json"
    check_contract(["convert", plan, "-o", out, "-q"], [plan], [out], expect=0)
    assert "w\ufffdlls" in out.read_text(encoding="utf-8")
    name = Path(os.fsdecode(os.fsencode(str(tmp_path)) + b"/e\xff.json"))
    check_contract(["evaluate", base / "traj.csv", "--truth", base / "truth.csv", "--json", name],
                   [base], [name], expect=0)
    assert "e\ufffd.json" in json.loads(name.read_text(encoding="utf-8"))["command"][-1]


@pytest.mark.parametrize("bad", [b"\xff", b"\x00"], ids=["ff", "nul"])
def test_invalid_bytes_in_a_tum_trajectory(base, tmp_path, bad):
    from lfcs.io.trajectories.truth import read_truth

    t, poses = read_truth(base / "traj.csv")
    lines = ["# timestamp tx ty tz qx qy qz qw"] + [
        f"{ti!r} {x!r} {y!r} 0.0 0.0 0.0 {math.sin(th / 2)!r} {math.cos(th / 2)!r}"
        for ti, (x, y, th) in zip(t.tolist(), poses.tolist())]
    good = tmp_path / "good.tum"
    good.write_text("\n".join(lines) + "\n")
    check_contract(["evaluate", good, "--truth", base / "truth.csv"], [base, good], [], expect=0)
    src = tmp_path / "t.tum"
    offset = damaged(good, src, line=4, column=3, bad=bad)
    problem = ("not UTF-8 text (byte 0xff" if bad == b"\xff" else "not text (NUL byte")
    refused(["evaluate", src, "--truth", base / "truth.csv"], [base, src],
            f"{src}: line 4: {problem} at offset {offset}")
