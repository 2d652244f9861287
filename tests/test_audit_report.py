"""Audit report: summary, worst cells, zones, height comparison, schema."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import shapely
from pydantic import ValidationError

from lfcs.audit import SensorModel, audit
from lfcs.audit.observability import CLASSES
from lfcs.audit.report import CELL_BLOCK, CellColumns, compare_heights, summarize, zones_geojson
from lfcs.errors import LfcsError
from lfcs.io.results.audit_outputs import AuditReportModel, write_report
from lfcs.io.files.jsonfile import dump_json
from lfcs.linemap import LineMap


def corridor(length=30.0, width=2.0):
    v = np.array([(0, 0), (length, 0), (length, width), (0, width)], float)
    e = np.roll(v, -1, axis=0)
    d = e - v
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    return LineMap.from_faces(v, e, n)


@pytest.fixture(scope="module")
def result():
    return audit(corridor(), SensorModel(height=1.0, max_range=8.0), resolution=0.5)


def test_summary_fractions_and_worst_cells(result):
    report = result.report(map_info={"source": "corridor"})
    s = report["summary"]
    assert s["cells"] == len(result.cells)
    assert s["observable_fraction"] + s["degenerate_fraction"] + s["blind_fraction"] == \
        pytest.approx(1.0)
    assert s["observable_fraction"] == pytest.approx(np.mean(result.klass == 2))
    worst = report["worst_cells"]
    assert worst and all(w["class"] == "degenerate" for w in worst)
    lam = [w["min_eigenvalue"] for w in worst]
    assert lam == sorted(lam)
    assert all(abs(w["weak_direction_deg"] % 180) < 1e-3 or abs(w["weak_direction_deg"] - 180) < 1e-3
               for w in worst)


def test_report_validates_and_is_strict_json(result, tmp_path):
    report = result.report(map_info={"source": "corridor"})
    write_report(report, tmp_path / "r.json")
    text = (tmp_path / "r.json").read_text()
    assert text == dump_json(report)
    back = json.loads(text)
    AuditReportModel.model_validate(back)
    assert len(back["per_cell"]["x"]) == back["summary"]["cells"]
    assert set(back["per_cell"]["class"]) <= {"observable", "degenerate", "blind"}
    assert back["summary"]["lines_at_height"] == 4
    eig = np.array(back["per_cell"]["eigenvalues"])
    assert (np.diff(eig, axis=1) >= 0).all()
    degenerate = np.array(back["per_cell"]["class"]) == "degenerate"
    vec = np.abs(np.array(back["per_cell"]["weakest_eigenvector"])[degenerate])
    np.testing.assert_allclose(vec[:, 0], 1.0, atol=1e-3)      # along the corridor axis



def _whole_lists(cells, pc):
    """The per-cell arrays as the report held them before :class:`CellColumns`: lists of all
    the cells (6 significant digits for x, y; 4 for the rest; None for NaN)."""
    def r(values, digits=4):
        return [float(f"{v:.{digits}g}") if np.isfinite(v) else None
                for v in np.asarray(values, float).ravel()]

    return {"x": r(cells[:, 0], 6), "y": r(cells[:, 1], 6),
            "class": [CLASSES[k] for k in pc["klass"]], "min_eigenvalue": r(pc["min_eigenvalue"]),
            "mean_min_eigenvalue": r(pc["mean_min_eigenvalue"]),
            "weak_direction_deg": r(np.degrees(pc["weak_direction"])),
            "weak_std": r(pc["weak_std"]), "std_x": r(pc["std"][:, 0]),
            "std_y": r(pc["std"][:, 1]), "std_theta": r(pc["std"][:, 2]),
            "n_lines": [int(v) for v in pc["n_lines"]],
            "eigenvalues": [r(row) for row in pc["eigenvalues"]],
            "weakest_eigenvector": [r(row) for row in pc["weakest_eigenvector"]],
            "observable_headings": r(pc["observable_headings"])}


def test_per_cell_blocks_write_the_whole_lists_bytes(result, tmp_path):
    """The report keeps its per-cell arrays as numpy arrays (no list of every cell) and
    writes, whatever the block size, the bytes of the whole lists it held before."""
    report = result.report(map_info={"source": "corridor"})
    assert isinstance(report["per_cell"], CellColumns)
    assert 7 < len(result.cells) < CELL_BLOCK  # blocks of 7 cut it, the default does not
    plain = {**report, "per_cell": _whole_lists(result.cells, result.per_cell)}
    AuditReportModel.model_validate(plain)
    expected = json.dumps(plain, indent=2, ensure_ascii=False) + "\n"
    for block in (1, 7, CELL_BLOCK):
        cut = {**report, "per_cell": replace(report["per_cell"], block=block)}
        write_report(cut, tmp_path / "r.json")
        assert (tmp_path / "r.json").read_text() == expected


def test_write_report_checks_the_per_cell_blocks_and_the_rest(result, tmp_path):
    """Per-cell arrays are checked against the model's types and the cell count as they are
    written (an error leaves no file); the rest of the report by the model first."""
    report = result.report(map_info={"source": "corridor"})
    cells = result.cells.copy()
    cells[-1, 0] = np.nan  # a null x: the model's x is a list of numbers
    with pytest.raises(LfcsError, match=r"per_cell\.x"):
        write_report({**report, "per_cell": CellColumns(cells, result.per_cell, 7)},
                     tmp_path / "r.json")
    short = {**report, "summary": {**report["summary"], "cells": len(cells) - 1}}
    with pytest.raises(LfcsError, match=r"per_cell\.x has \d+ values, summary\.cells"):
        write_report(short, tmp_path / "r.json")
    other = {"height": 0.3, **{k: report[k] for k in ("summary", "worst_cells", "per_cell")}}
    bad = {**report, "other_heights": [{**other, "per_cell": CellColumns(cells, result.per_cell)}]}
    with pytest.raises(LfcsError, match=r"other_heights\[0\]\.per_cell\.x"):
        write_report(bad, tmp_path / "r.json")
    wrong = {**report, "summary": {**report["summary"], "blind_fraction": 2.0}}
    with pytest.raises(ValidationError, match="blind_fraction"):
        write_report(wrong, tmp_path / "r.json")
    assert list(tmp_path.iterdir()) == []


def test_zones_are_unions_of_cell_squares(result):
    zones = zones_geojson(result.cells, result.klass, 0.5, properties={"height": 1.0})
    by_class = {f["properties"]["class"]: f for f in zones["features"]}
    degenerate = shapely.geometry.shape(by_class["degenerate"]["geometry"])
    n = int(np.sum(result.klass == 1))
    assert degenerate.area == pytest.approx(n * 0.25)
    # the middle of the corridor is one zone
    assert shapely.contains_xy(degenerate, 15.0, 1.0)
    assert not shapely.contains_xy(degenerate, 2.0, 1.0)
    assert by_class["blind"]["properties"]["cells"] == 0
    assert by_class["degenerate"]["properties"]["height"] == 1.0


def test_compare_heights_prefers_more_observable_cells():
    # a low box in a corridor gives extra lines at 0.3 m only
    box_v = np.array([(14, 0.5), (16, 0.5), (16, 1.5), (14, 1.5)], float)
    e = np.roll(box_v, -1, axis=0)
    d = e - box_v
    n = -np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    low = LineMap.from_faces(box_v, e, n, z=np.tile([0.0, 0.8], (4, 1)))
    m = LineMap.concatenate([corridor(), low])
    sensor = dict(max_range=8.0)
    summaries = {h: summarize(r.cells, r.per_cell)["summary"] for h, r in (
        (h, audit(m, SensorModel(height=h, **sensor), resolution=0.5)) for h in (0.3, 2.0))}
    assert summaries[0.3]["observable_fraction"] > summaries[2.0]["observable_fraction"]
    cmp = compare_heights(summaries)
    assert cmp["best_height"] == 0.3
    assert [row["height"] for row in cmp["heights"]] == [0.3, 2.0]
    assert "0.3 m" in cmp["reason"]


def test_summarize_empty():
    out = summarize(np.zeros((0, 2)), {"klass": np.zeros(0, int), "min_eigenvalue": np.zeros(0),
                                       "weak_std": np.zeros(0), "n_lines": np.zeros(0, int),
                                       "weak_direction": np.zeros(0)})
    assert out["summary"]["cells"] == 0 and out["worst_cells"] == []


def test_compare_heights_prefers_the_simpler_plane_when_both_are_observable():
    base = {"cells": 100, "observable_fraction": 1.0, "degenerate_fraction": 0.0,
            "blind_fraction": 0.0}
    summaries = {0.3: {**base, "mean_lines": 14.0, "median_min_eigenvalue": 5e5},
                 2.0: {**base, "observable_fraction": 0.995, "mean_lines": 5.0,
                       "median_min_eigenvalue": 2e5}}
    cmp = compare_heights(summaries)
    assert cmp["best_height"] == 2.0 and "simpler cross-section" in cmp["reason"]
    # outside the tolerance observability wins
    assert compare_heights(summaries, tolerance=0.001)["best_height"] == 0.3
