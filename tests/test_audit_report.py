"""Audit report: summary, worst cells, zones, height comparison, schema."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely

from lfcs.audit import SensorModel, audit
from lfcs.audit.report import compare_heights, summarize, zones_geojson
from lfcs.io.results.audit_outputs import AuditReportModel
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


def test_report_validates_and_is_strict_json(result):
    report = result.report(map_info={"source": "corridor"})
    AuditReportModel.model_validate(report)
    text = dump_json(report)
    back = json.loads(text)
    assert len(back["per_cell"]["x"]) == back["summary"]["cells"]
    assert set(back["per_cell"]["class"]) <= {"observable", "degenerate", "blind"}
    assert back["summary"]["lines_at_height"] == 4
    eig = np.array(back["per_cell"]["eigenvalues"])
    assert (np.diff(eig, axis=1) >= 0).all()
    degenerate = np.array(back["per_cell"]["class"]) == "degenerate"
    vec = np.abs(np.array(back["per_cell"]["weakest_eigenvector"])[degenerate])
    np.testing.assert_allclose(vec[:, 0], 1.0, atol=1e-3)      # along the corridor axis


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
