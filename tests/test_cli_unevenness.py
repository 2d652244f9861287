"""``lfcs unevenness`` through the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import assert_user_error, run_cli, shared_file


def _scans_file(path, rows):
    lines = ["# stamp angle_min angle_increment range_min range_max n ranges"]
    for t, ranges in rows:
        lines.append(f"{t} -0.5 0.01 0.05 20 {len(ranges)} " + " ".join(f"{r:.9f}" for r in ranges))
    path.write_text("\n".join(lines) + "\n")
    return path


def _wall(n=101):
    bearings = -0.5 + 0.01 * np.arange(n)
    return 3.0 / np.cos(bearings)


def test_flat_wall_and_a_person(tmp_path):
    wall = _wall()
    person = wall.copy()
    person[40:50] = 1.0  # an occluder halfway
    scans = _scans_file(tmp_path / "w.scans.txt", [(0.0, wall), (0.1, person), (0.2, wall)])
    out = tmp_path / "u.json"
    result = run_cli("unevenness", scans, "--json", out, "--png", tmp_path / "u.png")
    assert result.code == 0, result
    assert f"wrote {out} and {tmp_path / 'u.png'}" in result.out
    doc = json.loads(out.read_text())
    [record] = doc["inputs"]
    U = [s["U"] for s in record["scans"]]
    assert U[0] == pytest.approx(1.0, abs=1e-6) and U[2] == pytest.approx(1.0, abs=1e-6)
    assert U[1] > 1.5
    assert record["summary"]["U"]["mean"] == pytest.approx(np.mean(U))
    assert record["summary"]["U"]["variance"] == pytest.approx(np.var(U))
    assert record["scans"][0]["Rq"] == pytest.approx(0.0, abs=1e-6)
    assert (tmp_path / "u.png").read_bytes()[:4] == b"\x89PNG"
    assert "mean U" in result.out


def test_two_heights_ranked_and_upsilon(tmp_path):
    wall = _wall()
    person = wall.copy()
    person[20:30] = 1.5
    low = _scans_file(tmp_path / "low.scans.txt", [(0.0, person), (0.1, wall)])
    high = _scans_file(tmp_path / "high.scans.txt", [(0.0, wall), (0.1, wall)])
    out = tmp_path / "u.json"
    result = run_cli("unevenness", low, high, "--heights", "0.5,2.0", "--json", out, "-q")
    assert result.code == 0, result
    doc = json.loads(out.read_text())
    assert [r["height"] for r in doc["ranking"]] == [2.0, 0.5]
    upsilon = np.array(doc["upsilon"]["values"])
    assert upsilon[1, 0] < 1 < upsilon[0, 1]  # Upsilon_top,bottom < 1


def test_window_option(tmp_path):
    scans = _scans_file(tmp_path / "w.scans.txt", [(0.0, _wall())])
    out = tmp_path / "u.json"
    assert run_cli("unevenness", scans, "--json", out, "--window", "10", "-q").code == 0
    assert json.loads(out.read_text())["window"] == 10


def test_bad_inputs_are_one_line_errors(tmp_path):
    bad = tmp_path / "bad.scans.txt"
    bad.write_text("0.0 -0.5 0.01 0.05 20 3 1 2\n")
    out = tmp_path / "u.json"
    assert_user_error(run_cli("unevenness", bad, "--json", out), str(bad), "line 1", "truncated")
    assert not out.exists()
    unknown = tmp_path / "scans.dat"
    unknown.write_text("x")
    assert_user_error(run_cli("unevenness", unknown, "--json", out), "no log reader")
    empty = tmp_path / "empty.scans.txt"
    empty.write_text("# nothing\n")
    assert_user_error(run_cli("unevenness", empty, "--json", out), "no laser scans")
    assert_user_error(run_cli("unevenness", empty, "--json", tmp_path / "no" / "u.json"),
                      "does not exist")
    assert not out.exists()


@pytest.mark.realdata
def test_leg_tracker_time_variance_of_u(tmp_path):
    scans = shared_file("scans/leg-tracker-people.scans.txt.gz")
    out = tmp_path / "u.json"
    result = run_cli("unevenness", scans, "--json", out)
    assert result.code == 0, result
    summary = json.loads(out.read_text())["inputs"][0]["summary"]["U"]
    assert summary["count"] == 1265
    assert np.isfinite(summary["variance"]) and summary["variance"] > 0
    assert summary["mean"] > 1
    print(f"leg-tracker U: mean {summary['mean']:.4f}, variance {summary['variance']:.4f}")
