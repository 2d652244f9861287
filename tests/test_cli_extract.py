"""``lfcs extract`` through the CLI: JSON, pictures, options and bad input."""

import gzip
import json
import math

import numpy as np
import pytest
from conftest import assert_user_error, run_cli, shared_file

from lfcs.io.results.lines_json import read_lines_json


def room_log(path, scans=3, nan_line=None, truncate_line=None):
    """A CARMEN log of a robot in front of three walls (180 beams, 1 deg)."""
    phi = np.linspace(-np.pi / 2, np.pi / 2, 180)
    with np.errstate(divide="ignore"):
        walls = np.minimum.reduce([np.where(np.cos(phi - a) > 1e-9, r / np.cos(phi - a), np.inf)
                                   for r, a in ((2.5, -np.pi / 2), (3.0, 0.0), (2.0, np.pi / 2))])
    rows = ["# synthetic room\n"]
    for k in range(scans):
        ranges = " ".join(f"{v:.4f}" for v in walls)
        if nan_line == k:
            ranges = ranges.replace(f"{walls[7]:.4f}", "nan", 1)
        rows.append(f"ODOM 0 0 0 0 0 0 {10 + k:.2f} host 0\n")
        line = f"FLASER 180 {ranges} 0 0 0 0 0 0 {10.5 + k:.2f} host 0\n"
        if truncate_line == k:
            line = line[: len(line) // 2] + "\n"
        rows.append(line)
    path.write_text("".join(rows))
    return path


def test_extract_json_matches_the_scene(tmp_path):
    log = room_log(tmp_path / "room.clf")
    out = tmp_path / "lines.json"
    result = run_cli("extract", log, "--json", out)
    assert result.code == 0, result
    assert "3 scans, 9 lines" in result.out
    doc = read_lines_json(out)
    assert [s.t for s in doc.scans] == [10.5, 11.5, 12.5]
    lines = doc.scans[0].lines
    assert [l.rho for l in lines] == pytest.approx([2.5, 3.0, 2.0], abs=1e-4)  # 0.1 mm log
    assert lines[1].alpha == pytest.approx(0.0, abs=1e-4) and lines[1].n_points > 40
    assert lines[1].start[1] < lines[1].end[1]  # scan order
    raw = json.loads(out.read_text())
    assert set(raw) == {"scans"} and set(raw["scans"][0]["lines"][0]) == {
        "rho", "alpha", "covariance", "n_points", "start", "end"}


def test_limit_png_extractor_and_fov(tmp_path):
    log = room_log(tmp_path / "room.clf.gz", scans=4)
    log.write_bytes(gzip.compress(log.read_bytes()))
    out, pictures = tmp_path / "lines.json", tmp_path / "pictures"
    result = run_cli("extract", log, "--json", out, "--png", pictures, "--png-every", "2",
                     "--limit", "3", "--extractor", "split-and-merge", "--fov", "180", "-q")
    assert result.code == 0, result
    assert len(read_lines_json(out).scans) == 3
    names = sorted(p.name for p in pictures.iterdir())
    assert names == ["scan-000000.png", "scan-000002.png"]
    assert (pictures / names[0]).read_bytes()[:4] == b"\x89PNG"
    wide = tmp_path / "wide.json"
    assert run_cli("extract", log, "--json", wide, "--fov", "270", "-q").code == 0
    assert read_lines_json(wide).scans[0].lines[1].alpha != pytest.approx(0.0, abs=1e-3)


@pytest.mark.parametrize("case, needles", [
    ("truncated", ["line 5", "FLASER truncated"]),
    ("nan", ["line 3", "NaN"]),
    ("missing", ["no such file"]),
])
def test_bad_input_one_line_exit_2_no_output(tmp_path, case, needles):
    log = tmp_path / "room.clf"
    if case == "truncated":
        room_log(log, truncate_line=1)
    elif case == "nan":
        room_log(log, nan_line=0)
    out = tmp_path / "lines.json"
    result = run_cli("extract", log, "--json", out, "--png", tmp_path / "png")
    assert_user_error(result, str(log), *needles)
    assert not out.exists() and not (tmp_path / "png").exists()
    assert not any(p.name.startswith(".lines") for p in tmp_path.iterdir())


def test_bad_options(tmp_path):
    log = room_log(tmp_path / "room.clf")
    assert_user_error(run_cli("extract", log, "--json", tmp_path / "o.json", "--extractor",
                              "split-and-merg"), "did you mean 'split-and-merge'")
    assert_user_error(run_cli("extract", log, "--json", tmp_path / "no" / "o.json"),
                      "does not exist")
    other = tmp_path / "room.txt"
    other.write_text("x")
    assert_user_error(run_cli("extract", other, "--json", tmp_path / "o.json"),
                      "no log reader")
    usage = run_cli("extract", log, "--json", tmp_path / "o.json", "--png", log)
    assert usage.code == 2 and "is a file" in usage.err and "Traceback" not in usage.err
    empty = tmp_path / "empty.clf"
    empty.write_text("# nothing\n")
    assert_user_error(run_cli("extract", empty, "--json", tmp_path / "o.json"), "no laser scans")


@pytest.mark.realdata
def test_intel_head_through_the_cli(tmp_path):
    out = tmp_path / "intel.json"
    result = run_cli("extract", shared_file("logs/intel.clf.gz"), "--json", out, "--limit", "200")
    assert result.code == 0, result
    scans = read_lines_json(out).scans
    assert len(scans) == 200 and all(1 <= len(s.lines) <= 20 for s in scans)
    assert all(l.covariance[0][0] > 0 and l.covariance[1][1] > 0 for s in scans for l in s.lines)
