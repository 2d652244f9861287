"""Issue #14 regressions: each traceback, hang and garbage-accepted case, through the CLI.

Every case must end with exit 2 and one line ``lfcs: error: FILE: ...`` that
names the file (or the limit and the variable that raises it), the inputs
unchanged and no output.  No time limit but the hang guard of
:func:`~lfcs.testing.contract.check_contract`: the CPU seconds of the cases that once hung
are figures of ``benchmarks/bench_bad_input.py``.
"""

import gzip
import json
import math
import zlib

import ezdxf
import numpy as np
import pytest

from lfcs.io.maps.mapjson import write_map
from lfcs.linemap import LineMap
from lfcs.simulation import simple as sm
from lfcs.testing.bags import scan_bag
from lfcs.testing.contract import check_contract, room_log, room_map, run_inprocess

ROOM = [([0, 0], [6, 0]), ([6, 0], [6, 4]), ([6, 4], [0, 4]), ([0, 4], [0, 0])]


def segments_plan(path, segs, units="m"):
    path.write_text(json.dumps({"units": units, "segments": [
        {"start": a, "end": b, "layer": "walls"} for a, b in segs]}))
    return path


def dxf_doc(insunits=6):
    doc = ezdxf.new("R2013")
    doc.header["$INSUNITS"] = insunits
    for a, b in ROOM:
        doc.modelspace().add_line(a, b)
    return doc


def refused(args, inputs, *needles, outputs=()):
    """Exit 2 naming the needles (no time limit but check_contract's hang guard; the CPU
    seconds of the cases that once hung: ``benchmarks/bench_bad_input.py``)."""
    res = check_contract(args, inputs, outputs, expect=2)
    for needle in needles:
        assert needle in res.err, res
    return res


# --- tracebacks --------------------------------------------------------------------------------

def test_layer_name_with_bytes_invalid_in_its_encoding(tmp_path):
    """A byte UTF-8 cannot decode in a layer name (fuzz: a flipped byte) was kept by ezdxf as
    a lone surrogate and crashed the UTF-8 map writer; it is U+FFFD in the map now."""
    doc = dxf_doc()
    doc.layers.add("walls")
    for e in doc.modelspace():
        e.dxf.layer = "walls"
    plain = tmp_path / "plain.dxf"
    doc.saveas(plain)
    data = plain.read_bytes()
    assert b"\n  8\nwalls\n" in data
    bad = tmp_path / "bad.dxf"
    bad.write_bytes(data.replace(b"\n  8\nwalls\n", b"\n  8\nw\xbclls\n", 1))
    out = tmp_path / "m.json"
    res = check_contract(["convert", bad, "-o", out], [bad], [out], expect=0)
    assert res.code == 0, res
    layers = {f["layer"] for f in json.loads(out.read_text(encoding="utf-8"))["lines"]}
    assert "w\ufffdlls" in layers and "walls" in layers


@pytest.mark.parametrize("command", ["validate", "convert", "audit", "render", "run-map",
                                     "run-config", "export-grid", "simulate", "signoff"])
def test_json_nested_5000_deep(tmp_path, command):
    deep = tmp_path / "deep.json"
    deep.write_text('{"lines": ' + "[" * 5000 + "]" * 5000 + "}")
    log, m, out = room_log(tmp_path / "l.clf"), room_map(tmp_path / "m.json"), tmp_path / "o"
    args = {"validate": ["validate", deep], "convert": ["convert", deep, "-o", out],
            "audit": ["audit", deep, "--json", out],
            "render": ["render", deep, "-o", tmp_path / "r.png"],
            "run-map": ["run", "--map", deep, "--log", log, "--out", out],
            "run-config": ["run", "--map", m, "--log", log, "--config", deep, "--out", out],
            "export-grid": ["export-grid", deep, "--height", "1", "--resolution", "0.1",
                            "-o", tmp_path / "g.yaml"],
            "simulate": ["simulate", deep, "--height", "1", "-o", tmp_path / "o.jsonl",
                         "--truth", tmp_path / "t.csv"],
            "signoff": ["signoff", deep, "--json", out]}[command]
    refused(args, [tmp_path], str(deep), "LFCS_MAX_JSON_DEPTH", outputs=[out])


def yaml_alias_bomb(path):
    """A layer config of nine levels of ten aliases each (a billion ones when expanded)."""
    rows = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    rows += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 10) + "]" for k in range(1, 9)]
    path.write_text("\n".join(rows) + "\n")
    return path


def test_deep_jsonl_record_and_yaml_alias_bomb(tmp_path):
    log = tmp_path / "deep.jsonl"
    log.write_text('{"type": "odom", "t": 1, "pose": ' + "[" * 3000 + "]" * 3000 + "}\n")
    refused(["extract", log, "--json", tmp_path / "l.json"], [tmp_path], str(log),
            "JSON nesting depth")
    bomb = yaml_alias_bomb(tmp_path / "layers.yaml")
    refused(["validate", bomb], [tmp_path], str(bomb), "YAML aliases")


def test_corrupt_gzip_stream(tmp_path):
    good = gzip.compress(b'{"type": "odom", "t": 1.0, "pose": [0, 0, 0]}\n' * 2000)
    log = tmp_path / "bad.jsonl.gz"
    for offset in range(20, len(good) - 20):  # a corruption that zlib itself rejects
        data = good[:offset] + bytes([good[offset] ^ 0xFF]) + good[offset + 1:]
        try:
            gzip.decompress(data)
        except zlib.error:
            break
    else:  # pragma: no cover
        pytest.fail("no zlib.error corruption found")
    log.write_bytes(data)
    refused(["extract", log, "--json", tmp_path / "l.json"], [tmp_path], str(log))
    refused(["run", "--map", room_map(tmp_path / "m.json"), "--log", log, "--out",
             tmp_path / "t.csv"], [tmp_path], str(log))


def _nested_blocks(path, levels, twice=False):
    doc = dxf_doc()
    block = doc.blocks.new("B0")
    block.add_line((0, 0), (5, 0))
    block.add_line((5, 0), (5, 4))
    for k in range(1, levels):
        block = doc.blocks.new(f"B{k}")
        block.add_blockref(f"B{k - 1}", (0, 0))
        if twice:
            block.add_blockref(f"B{k - 1}", (0.001, 0))
    doc.modelspace().add_blockref(f"B{levels - 1}", (0, 0))
    doc.saveas(path)
    return path


def test_2000_nested_inserts(tmp_path):
    plan = _nested_blocks(tmp_path / "n.dxf", 2000)
    for args in (["convert", plan, "-o", tmp_path / "o.json"], ["validate", plan]):
        refused(args, [tmp_path], str(plan), "depth of nested block references",
                "LFCS_MAX_BLOCK_DEPTH")


def test_exponential_blocks(tmp_path, monkeypatch):
    plan = _nested_blocks(tmp_path / "exp.dxf", 32, twice=True)
    monkeypatch.setenv("LFCS_MAX_DXF_SEGMENTS", "50000")  # the default (2,000,000) takes ~5 s
    refused(["convert", plan, "-o", tmp_path / "o.json"], [tmp_path], str(plan),
            "exceeds the limit of 50,000 segments", "LFCS_MAX_DXF_SEGMENTS")
    monkeypatch.setenv("LFCS_MAX_BLOCK_DEPTH", "10")
    refused(["audit", plan, "--json", tmp_path / "a.json"], [tmp_path], "limit of 10 levels")


def minsert_plan(path):
    """A DXF with one MINSERT of 100,000 x 100,000 copies of a line."""
    doc = dxf_doc()
    doc.blocks.new("R").add_line((0, 0), (1, 0))
    ins = doc.modelspace().add_blockref("R", (0, 0))
    ins.dxf.row_count = ins.dxf.column_count = 100_000
    ins.dxf.row_spacing = ins.dxf.column_spacing = 2
    doc.saveas(path)
    return path


def test_minsert_100000_by_100000(tmp_path):
    plan = minsert_plan(tmp_path / "minsert.dxf")
    refused(["convert", plan, "-o", tmp_path / "o.json"], [tmp_path], str(plan),
            "copies of one MINSERT 10,000,000,000", "LFCS_MAX_MINSERT")


@pytest.mark.parametrize("kind", ["segments", "dxf", "map"])
def test_coordinates_of_1e308(tmp_path, kind):
    if kind == "segments":
        plan = segments_plan(tmp_path / "p.json", ROOM + [([0, 0], [1e308, 1e308])])
    elif kind == "dxf":
        doc = dxf_doc()
        doc.modelspace().add_line((0, 0), (1e308, 0))
        plan = tmp_path / "p.dxf"
        doc.saveas(plan)
    else:
        plan = tmp_path / "p.json"
        write_map(sm.room_map(), plan)
        plan.write_text(plan.read_text().replace("10.0", "1e308"))
    for args in (["convert", plan, "-o", tmp_path / "o.json"], ["validate", plan],
                 ["audit", plan, "--json", tmp_path / "a.json"]):
        if kind == "map" and args[0] == "convert":
            continue
        refused(args, [tmp_path], str(plan), "from the origin")


def test_segment_5e_324_long(tmp_path):
    plan = segments_plan(tmp_path / "p.json", [([0, 0], [5e-324, 0]), ([0, 0], [0, 5e-324])])
    for args in (["convert", plan, "-o", tmp_path / "o.json"], ["validate", plan]):
        refused(args, [tmp_path], str(plan), "no segment is longer than 0.01 m")
    ok = segments_plan(tmp_path / "ok.json", ROOM + [([0, 0], [5e-324, 0])])
    res = check_contract(["convert", ok, "-o", tmp_path / "o.json"], [ok], [tmp_path / "o.json"],
                         expect=0)
    assert "1 short dropped" in res.err


@pytest.mark.parametrize("size, needle", [(10_000, "audit grid cells"),
                                          (2_000, "audit grid cells"), (1e6, "map extent")])
def test_audit_of_huge_maps(tmp_path, size, needle):
    m = tmp_path / "big.json"
    write_map(sm.room_map(size, 0.8 * size, pillars=()), m)
    var = "LFCS_MAX_AUDIT_CELLS" if "cells" in needle else "LFCS_MAX_MAP_EXTENT"
    refused(["audit", m, "--json", tmp_path / "a.json"], [tmp_path], str(m), needle, var)


def test_audit_of_a_map_at_1e300_and_a_circle_of_1e15_mm(tmp_path):
    m = tmp_path / "far.json"
    write_map(sm.room_map(), m)
    m.write_text(m.read_text().replace("10.0", "1e300"))
    refused(["audit", m, "--json", tmp_path / "a.json"], [tmp_path], str(m))
    doc = dxf_doc(insunits=4)
    doc.modelspace().add_circle((3000, 2000), 1e15)
    plan = tmp_path / "circle.dxf"
    doc.saveas(plan)
    refused(["audit", plan, "--json", tmp_path / "a.json"], [tmp_path], str(plan))


def long_lines_map(path):
    """A map of 3,000 random lines of 9 km each in a 1 km square."""
    rng = np.random.default_rng(0)
    s, a = rng.uniform(0, 1000, (3000, 2)), rng.uniform(0, 2 * np.pi, 3000)
    u = np.c_[np.cos(a), np.sin(a)]
    write_map(LineMap.from_faces(s, s + 9000 * u, np.c_[-u[:, 1], u[:, 0]]), path)
    return path


def test_export_grid_of_3000_lines_of_9_km(tmp_path):
    m = long_lines_map(tmp_path / "long.json")
    refused(["export-grid", m, "--height", "1", "--resolution", "0.05", "-o", tmp_path / "g.yaml"],
            [tmp_path], str(m), "occupancy-grid pixels", "LFCS_MAX_GRID_CELLS")
    # the grid of faces alone (the planner's inside of this 9 km soup costs ~100 s of distance
    # transform on its 90 million cells: docs/bad-input.md)
    res = check_contract(["export-grid", m, "--height", "1", "--resolution", "2", "--outside",
                          "free", "-o", tmp_path / "g.yaml", "-q"], [m], [tmp_path / "g.yaml"],
                         expect=0)
    assert (tmp_path / "g.pgm").stat().st_size > 4_000_000, res


def test_run_on_a_1000_km_map(tmp_path):
    m = tmp_path / "huge.json"
    write_map(sm.room_map(1e6, 8e5, pillars=()), m)
    res = refused(["run", "--map", m, "--log", room_log(tmp_path / "l.clf"), "--out",
                   tmp_path / "t.csv"], [tmp_path], str(m), "map extent")
    assert "plugin" not in res.err and "nan" not in res.err


@pytest.mark.parametrize("fields, needle", [({"ranges": []}, "0 beams"),
                                            ({"angle_min": math.nan}, "non-finite angle_min"),
                                            ({"angle_increment": math.inf}, "angle_increment")])
def test_bag_scans_with_no_beams_or_nan_angles(tmp_path, fields, needle):
    bag = scan_bag(tmp_path / "bag", [{}, fields])
    for command in ("unevenness", "extract"):
        refused([command, bag, "--json", tmp_path / "o.json"], [bag], str(bag), needle)


# --- garbage accepted -------------------------------------------------------------------------

def test_degenerate_dxf_curves_are_counted_or_rejected(tmp_path):
    doc = dxf_doc()
    doc.modelspace().add_circle((3, 2), 0)
    doc.modelspace().add_arc((3, 2), -1, 0, 90)
    plan = tmp_path / "c.dxf"
    doc.saveas(plan)
    res = check_contract(["convert", plan, "-o", tmp_path / "o.json"], [plan],
                         [tmp_path / "o.json"], expect=0)
    assert "ARC (radius <= 0) 1, CIRCLE (radius <= 0) 1" in res.err
    doc = dxf_doc()
    doc.modelspace().add_ellipse((3, 2), (1, 0), ratio=0.5)
    plan = tmp_path / "e.dxf"
    doc.saveas(plan)
    text = plan.read_text()
    at = text.index("\n 40\n0.5\n", text.index("ELLIPSE"))
    plan.write_text(text[:at] + "\n 40\nnan\n" + text[at + len("\n 40\n0.5\n"):])
    for args in (["convert", plan, "-o", tmp_path / "o2.json"], ["validate", plan]):
        refused(args, [plan], str(plan), "ELLIPSE", "non-finite")


@pytest.mark.parametrize("segs, needle", [
    ([([1, 1], [1, 1]), ([2, 2], [2, 2])], "no segment is longer than 0.01 m"),
    ([([0, 0], [1e308, 0]), ([1e308, 0], [1e308, 1e308])], "from the origin"),
])
def test_validate_gives_the_verdict_of_convert(tmp_path, segs, needle):
    plan = segments_plan(tmp_path / "p.json", segs)
    conv = refused(["convert", plan, "-o", tmp_path / "o.json"], [plan], needle)
    val = refused(["validate", plan], [plan], needle)
    assert conv.err == val.err


def test_validate_counts_what_clean_up_drops(tmp_path):
    plan = segments_plan(tmp_path / "p.json", ROOM + [([1, 1], [1, 1]), ([2, 2], [2, 2])])
    res = check_contract(["validate", plan], [plan], [], expect=0)
    assert "2 short segment(s) dropped" in res.out, res


def test_unit_checker_is_not_hidden_by_one_outlier_measure(tmp_path):
    """Declared mm, drawn in inches, walls drawn 1.5 in thick: 'in' makes 2 of 3 measures fit."""
    doc = ezdxf.new("R2013")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    w, h, t = 866.0, 571.0, 1.5
    for off in (0.0, t):
        pts = [(off, off), (w - off, off), (w - off, h - off), (off, h - off)]
        for a, b in zip(pts, pts[1:] + pts[:1]):
            msp.add_line(a, b)
    for x in (300.0, 400.0, 500.0, 600.0):  # inner double walls, a 30 in door swing each
        msp.add_line((x, t), (x, h - t))
        msp.add_line((x + t, t), (x + t, h - t))
        msp.add_arc((x + t, 200.0), 30.0, 0, 90)
        msp.add_line((x + t, 200.0), (x + t, 230.0))
    plan = tmp_path / "house.dxf"
    doc.saveas(plan)
    res = check_contract(["convert", plan, "-o", tmp_path / "o.json"], [plan],
                         [tmp_path / "o.json"], expect=0)
    assert "likely in 'in' (2 of 3 measures plausible; use --units in)" in res.err, res


# --- messages ---------------------------------------------------------------------------------

def test_numpy_warnings_never_precede_the_error_line(tmp_path):
    plan = segments_plan(tmp_path / "p.json", ROOM + [([0, 0], [1e308, 1e308])])
    res = run_inprocess("audit", plan, "--json", tmp_path / "a.json")
    assert res.code == 2 and res.err.count("\n") == 1 and "Warning" not in res.err, res


# --- damaged DXF ------------------------------------------------------------------------------

def test_damaged_dxf_is_recovered_and_truncated_only_when_it_ends_early(tmp_path):
    good = tmp_path / "good.dxf"
    dxf_doc().saveas(good)
    text = good.read_text()
    damaged = tmp_path / "damaged.dxf"  # complete, but the strict reader refuses it
    damaged.write_text(text.replace("  2\nHEADER", "  2\nHEADR", 1))
    res = check_contract(["convert", damaged, "-o", tmp_path / "o.json"], [damaged],
                         [tmp_path / "o.json"], expect=0)
    assert "repaired  strict read failed 1" in res.err, res
    assert "8 out" in res.err
    cut = tmp_path / "cut.dxf"
    cut.write_text(text[: len(text) // 2])
    refused(["convert", cut, "-o", tmp_path / "o2.json"], [cut], str(cut), "truncated DXF file")
    broken = tmp_path / "broken.dxf"  # complete, unrepairable
    broken.write_text(text.replace("\n  0\nLINE\n", "\n  0\nLINE\n  8\n", 1))
    res = refused(["validate", broken], [broken], str(broken), "not a valid DXF file")
    assert "truncated" not in res.err


def test_an_unexpected_exception_is_one_line_exit_70(tmp_path, monkeypatch):
    import lfcs.io.maps.mapjson as mapjson

    def bug(*args, **kwargs):
        raise TypeError("simulated bug")

    monkeypatch.setattr(mapjson, "read_map", bug)
    m = room_map(tmp_path / "m.json")
    res = run_inprocess("render", m, "-o", tmp_path / "r.png")
    assert res.code == 70 and res.escaped is None, res
    assert res.err.splitlines() == ["lfcs: internal error: TypeError: simulated bug (a bug; rerun "
                                    "with LFCS_DEBUG=1 for the traceback and please report it)"]
    assert not (tmp_path / "r.png").exists()
    monkeypatch.setenv("LFCS_DEBUG", "1")
    assert isinstance(run_inprocess("render", m, "-o", tmp_path / "r.png").escaped, TypeError)


def test_a_disk_error_while_writing_is_one_line_and_leaves_nothing(tmp_path, monkeypatch):
    import errno
    import os

    import lfcs.io.files.outputs as outputs

    def full(src, dst):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dst))

    m = room_map(tmp_path / "m.json")
    monkeypatch.setattr(outputs.os, "replace", full)  # os.replace everywhere: the disk is full
    res = run_inprocess("render", m, "-o", tmp_path / "r.png")
    assert res.code == 2 and res.err.splitlines() == [
        f"lfcs: error: {tmp_path / 'r.png'}: cannot be written: No space left on device"], res
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.json"]


@pytest.mark.parametrize("kind", ["segments in cm read as metres", "a 2 km circle"])
def test_audit_size_is_refused_before_the_free_space_is_worked_out(tmp_path, monkeypatch, kind):
    """Issue 20: a segments plan drawn in centimetres without a units key (audited for 175 s
    with 4.9 GB) and a DXF with one 2 km circle (refused after 100 s of free-space work) are
    refused by the cell limit on the map's bounds, before any free space is worked out."""
    def no_work(*args, **kwargs):
        raise AssertionError("the free space was worked out before the size check")

    monkeypatch.setattr("lfcs.audit.free_space", no_work)
    if kind.startswith("segments"):
        plan = tmp_path / "cm.json"
        plan.write_text(json.dumps({"segments": [
            {"start": a, "end": b} for a, b in [([0, 0], [2400, 0]), ([2400, 0], [2400, 800]),
                                                ([2400, 800], [0, 800]), ([0, 800], [0, 0]),
                                                ([900, 0], [900, 700])]]}))
    else:
        doc = dxf_doc()
        doc.modelspace().add_circle((0, 0), 1000.0)
        plan = tmp_path / "circle.dxf"
        doc.saveas(plan)
    refused(["audit", plan, "--json", tmp_path / "a.json"], [tmp_path], str(plan),
            "audit grid cells", "LFCS_MAX_AUDIT_CELLS")


def test_audit_memory_is_estimated_and_refused_up_front(tmp_path, monkeypatch):
    from lfcs.audit.area_coverage import audit_memory_mb

    m = tmp_path / "room.json"
    write_map(sm.room_map(), m)
    out = tmp_path / "a.json"
    res = check_contract(["audit", m, "--json", out, "-q"], [m], [out], expect=0)
    cells = json.loads(out.read_text())["summary"]["cells"]
    out.unlink()
    # two heights hold twice the cells; eight headings cost more per cell
    need = audit_memory_mb(2 * cells, 8)
    assert need > audit_memory_mb(2 * cells, 1) > audit_memory_mb(cells, 1)
    monkeypatch.setenv("LFCS_MAX_AUDIT_MEMORY", str(int(need) - 1))
    args = ["audit", m, "--compare-heights", "0.3", "2.0", "--fov", "270", "--headings", "8",
            "--json", out]
    res = refused(args, [tmp_path], str(m), "estimated audit memory", "LFCS_MAX_AUDIT_MEMORY",
                  f"{2 * cells:,} cells at 8 heading(s)")
    monkeypatch.setenv("LFCS_MAX_AUDIT_MEMORY", str(int(need) + 1))
    check_contract(args, [m], [out], expect=0)
