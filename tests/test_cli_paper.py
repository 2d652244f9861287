"""``lfcs paper correcting-power`` through the CLI."""

from __future__ import annotations

import json

import numpy as np
from conftest import assert_user_error, run_cli

from lfcs.paper.tables import PAPER_TABLES


def test_correcting_power_tables(tmp_path):
    out = tmp_path / "cp.json"
    result = run_cli("paper", "correcting-power", "--json", out)
    assert result.code == 0, result
    doc = json.loads(out.read_text())
    for name in ("table2", "table3"):
        table = doc[name]
        assert table["rows"] == [2, 4, 6, 8, 10]
        assert table["columns"] == list(PAPER_TABLES[name]["columns"])
        values, paper = np.array(table["values"]), np.array(table["paper"])
        assert values.shape == paper.shape == (5, len(table["columns"]))
        np.testing.assert_array_equal(paper, PAPER_TABLES[name]["values"])
        assert abs(table["max_abs_deviation"] - np.abs(values - paper).max()) < 1e-3
    assert doc["table2"]["columns"][0] == "2-1" and doc["table3"]["columns"][-1] == "12-10"
    assert np.abs(np.array(doc["table3"]["values"]) - doc["table3"]["paper"]).max() <= 0.10
    assert "table2" in result.out and "table3" in result.out and "max |deviation|" in result.out
    for name in ("table2", "table3"):  # every printed cell: our value, the paper's, the gap
        table = doc[name]
        for ours_row, paper_row in zip(table["values"], table["paper"]):
            for ours, paper in zip(ours_row, paper_row):
                cell = f"{ours:.2f} ({paper:.2f}) [{ours - paper:+.2f}]"
                assert cell in result.out, (name, cell)
        assert f"max |deviation| = {table['max_abs_deviation']:.3f}" in result.out


def test_sampling_and_formulation_options(tmp_path):
    out = tmp_path / "cp.json"
    result = run_cli("paper", "correcting-power", "--json", out, "--samples", "5",
                     "--formulation", "origin", "-q")
    assert result.code == 0 and result.out == "", result
    doc = json.loads(out.read_text())
    assert doc["setup"]["samples"] == 5 and doc["setup"]["formulation"] == "origin"
    # the exact covariance at the origin does not reproduce the paper (documented)
    assert doc["table3"]["max_abs_deviation"] > 0.3


def test_missing_output_directory(tmp_path):
    assert_user_error(run_cli("paper", "correcting-power", "--json", tmp_path / "x" / "cp.json"),
                      "does not exist")
