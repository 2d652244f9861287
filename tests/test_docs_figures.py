"""Every figure quoted in README.md and docs/*.md, recomputed by the command beside it.

Each test runs the command (or the API call) a document shows and asserts the printed
value at the precision the document prints it, and that the document still says so.
Speed figures are machine-dependent: they come from ``benchmarks/`` and are marked as
such in the documents, not asserted here.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from conftest import ROOT, shared_file


class Ran:
    """What a command printed and returned (``code``, ``out``, ``err``)."""

    def __init__(self, code, out, err):
        self.code, self.out, self.err = code, out, err

    def __repr__(self):
        return f"Ran(code={self.code}, out={self.out[-500:]!r}, err={self.err[-500:]!r})"


def run_cli(*args, cwd=None) -> Ran:
    """``lfcs ARGS`` in this process (``lfcs.cli.main.main``): no interpreter start-up per call."""
    import contextlib
    import io
    import os

    from lfcs.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main([str(a) for a in args])
                code = 0
            except SystemExit as exc:
                code = exc.code
    finally:
        os.chdir(here)
    return Ran(code, out.getvalue(), err.getvalue())


def doc_text(name: str) -> str:
    """A document with its whitespace collapsed (figures may wrap across lines)."""
    return " ".join((ROOT / name).read_text().split())


def assert_doc_says(name: str, *phrases: str) -> None:
    text = doc_text(name)
    for phrase in phrases:
        assert " ".join(phrase.split()) in text, f"{name} does not say {phrase!r}"


def md_rows(name: str, first_cell: str):
    """Cells of the markdown table rows of a document starting with ``| first_cell |``."""
    rows = []
    for line in (ROOT / name).read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells[0] == first_cell:
            rows.append(cells)
    assert rows, f"{name}: no table row starting with {first_cell!r}"
    return rows


def minus(s: str) -> str:
    return s.replace("−", "-").replace("*", "").strip()


# --- the office sample: README.md and docs/maps.md --------------------------------------

@pytest.fixture(scope="module")
def office(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("office")
    out = tmp / "map.json"
    result = run_cli("convert", "maps/office.dxf", "--layer-config", "maps/office-layers.toml",
                     "-o", out, cwd=ROOT)
    assert result.code == 0, result
    return out, result


def test_convert_summary_of_the_office_is_the_one_in_maps_md(office):
    out, result = office
    text = (ROOT / "docs" / "maps.md").read_text()
    block = text.split("`convert` prints a summary on standard error:", 1)[1]
    block = block.split("```", 2)[1].strip("\n")
    printed = result.err.strip("\n").replace(str(out), "map.json")
    assert printed == block


def test_office_map_has_154_faces(office):
    out, _ = office
    result = run_cli("validate", out)
    assert result.code == 0, result
    assert re.search(r"lfcs map, 154 lines \(", result.out), result
    assert_doc_says("README.md", "line map (154 oriented faces")
    assert_doc_says("docs/maps.md", "OK: map.json: lfcs map, 154 lines (...)")


def test_export_grid_yaml_of_maps_md(office, tmp_path):
    out, _ = office
    yaml = tmp_path / "map.yaml"
    result = run_cli("export-grid", out, "--height", "1.0", "--resolution", "0.05", "-o", yaml)
    assert result.code == 0, result
    text = (ROOT / "docs" / "maps.md").read_text()
    block = text.split("and writes `map.yaml` + `map.pgm`", 1)[1].split("```yaml", 1)[1]
    assert yaml.read_text().strip() == block.split("```", 1)[0].strip()
    pgm = (tmp_path / "map.pgm").read_bytes()
    tokens = [t for line in pgm.split(b"\n")[:5] if not line.startswith(b"#")
              for t in line.split()][:4]  # P5, width, height, maxval
    width, height = int(tokens[1]), int(tokens[2])
    assert {0, 254} <= set(np.frombuffer(pgm[-width * height:], np.uint8)) <= {0, 205, 254}
    assert_doc_says("docs/maps.md", "0 (occupied), 254 (free), 205 (unknown)")


def test_defaults_quoted_in_maps_md():
    from lfcs.mapping import cleanup, map_covariance, orientation

    assert (cleanup.DEFAULT_SNAP, cleanup.DEFAULT_MIN_LENGTH) == (0.005, 0.01)
    assert (orientation.DEFAULT_MAX_WALL_THICKNESS, orientation.DEFAULT_MAX_SOLID_AREA,
            orientation.DEFAULT_MAX_PAIR_GAP) == (0.8, 1.5, 0.6)
    assert map_covariance.DEFAULT_SIGMA == 0.02
    assert_doc_says("docs/maps.md", "closer than 5 mm are snapped", "shorter than 1 cm",
                    "`max_wall_thickness` = 0.8 m", "`max_solid_area` = 1.5 m²",
                    "`max_pair_gap` = 0.6 m", "default 2 cm")


MAPS_REAL = [  # plan, --layers, the row of docs/maps.md's table of real plans
    ("ceco-house", "wall*,doorswindows", "`wall*`, `doorswindows`"),
    ("ceco-house", None, "all (site plan with 6500 plant lines)"),
    ("barcelona-pavilion", "Walls,Columns,Crystal,Doors", "`Walls`, `Columns`, `Crystal`, `Doors`"),
    ("barcelona-pavilion", None, "all (floor-tile grid, furniture)"),
    ("hal9k-hackerspace", None, "all (cm, `$INSUNITS` 5)"),
]


@pytest.mark.realdata
@pytest.mark.parametrize("name, layers, label", MAPS_REAL)
def test_real_plan_rows_of_maps_md(tmp_path, name, layers, label):
    plan = shared_file(f"dxf/{name}.dxf")
    args = ["--layers", layers] if layers else []
    result = run_cli("convert", plan, *args, "-o", tmp_path / "m.json")
    assert result.code == 0, result
    err = result.err
    lines = re.search(r"lines +(\d+) out", err).group(1)
    w, h = re.search(r"\(([\d.]+) x ([\d.]+) m\)", err).groups()
    share = re.search(r"(\d+)% of face length one-sided", err).group(1)
    rules = dict(re.findall(r"(solid-boundary|parallel-pair|two-sided) (\d+)", err))
    row = [r for r in md_rows("docs/maps.md", f"`{name}.dxf`") if r[1] == label][0]
    assert row[2] == lines
    assert row[3] == f"{w} × {h} m"
    assert row[4].startswith(f"{share} %")
    for rule, count in re.findall(r"(solid-boundary|parallel-pair|two-sided) (\d+)", row[4]):
        assert rules[rule] == count, (rule, row[4], err)
    if name == "ceco-house" and layers is None:  # the audit reads the same plan without a config
        assert_doc_says("docs/audit.md", f"has {int(lines):,} faces (its vegetation and hatches)")


@pytest.mark.realdata
def test_plant_lines_and_segment_counts_of_maps_md():
    from lfcs.io.plans.dxf_reader import read_dxf_plan
    from lfcs.mapping.plan import PlanReadOptions

    counts = {}
    for name in ("ceco-house", "barcelona-pavilion", "hal9k-hackerspace"):
        plan = read_dxf_plan(shared_file(f"dxf/{name}.dxf"), PlanReadOptions())
        counts[name] = len(plan.segments)
        if name == "ceco-house":
            assert len(set(plan.layer)) == 10  # "all 10"
            plants = int(np.sum(np.asarray(plan.layer) == "plants"))
            assert round(plants, -2) == 6500, plants
    walls = {name: len(read_dxf_plan(shared_file(f"dxf/{name}.dxf"),
                                     PlanReadOptions(layers=layers)).segments)
             for name, layers in (("ceco-house", ["wall*", "doorswindows"]),
                                  ("barcelona-pavilion", ["Walls", "Columns", "Crystal", "Doors"]))}
    # door symbols left out (lfcs.mapping.doors): 87, 57 and 42 segments; lines through a
    # doorway cut (lfcs.mapping.doors.doorways): the pavilion's 2 floor-tile joints along its two
    # double doors, one piece left of each; hal9k's 8 wall lines through its 14 doorways,
    # 21 pieces left (the north facade's 5 doorways, two of them a double door: 5 pieces)
    assert counts == {"ceco-house": 7799, "barcelona-pavilion": 4123, "hal9k-hackerspace": 98}
    assert walls == {"ceco-house": 261, "barcelona-pavilion": 321}
    assert_doc_says("docs/maps.md", "all 10 (7799 segments, 6500 of them vegetation)",
                    "all (4123 segments)", "all (98 segments)",
                    "`wall*`, `doorswindows` (261 segments)",
                    "`Walls`, `Columns`, `Crystal`, `Doors` (321 segments)")


# --- README.md, conventions ---------------------------------------------------------------

def test_default_noise_quoted_in_readme():
    from lfcs.noise import PAPER_NOISE, PolarNoise

    assert PolarNoise() == PAPER_NOISE
    assert round(PAPER_NOISE.sigma_range * 1000) == 26
    assert round(math.degrees(PAPER_NOISE.sigma_bearing), 3) == 0.125
    assert_doc_says("README.md", "(σ_d = 26 mm, σ_φ = 0.125° by default)")


# --- docs/audit.md ---------------------------------------------------------------------

AUDIT_ROWS = {  # plan: (cells, lines 0.3 / 2.0, obs 0.3, obs 2.0, degenerate 2.0, lambda 0.3 / 2.0)
    "barcelona-pavilion": None, "ceco-house": None, "hal9k-hackerspace": None}


def _pct(fraction: float) -> str:
    """The table's style: one decimal, '100 %' and '0 %' for exact ends."""
    if fraction in (0.0, 1.0):
        return f"{round(100 * fraction)} %"
    return f"{100 * fraction:.1f} %"


@pytest.mark.realdata
@pytest.mark.parametrize("name", sorted(AUDIT_ROWS))
def test_real_plan_rows_of_audit_md(tmp_path, name):
    plan = shared_file(f"dxf/{name}.dxf")
    out = tmp_path / f"{name}.json"
    result = run_cli("audit", plan, "--layer-config", ROOT / "docs" / "audit-layers" / f"{name}.toml",
                     "--door-gap", "2.5", "--compare-heights", "0.3", "2.0", "--json", out, "-q")
    assert result.code == 0, result
    report = json.loads(out.read_text())
    by_h = {h["height"]: h for h in report["comparison"]["heights"]}
    low, high = by_h[0.3], by_h[2.0]
    assert low["cells"] == high["cells"]
    row, areas = md_rows("docs/audit.md", name)  # the table of classes, then of areas
    s = report["summary"]
    assert areas[2] == f"{s['audited_area_m2']:.2f} m² ({s['cells']:,} cells)"
    assert areas[3] == (f"{s['outdoor_area_m2']:.2f} m²" if s["outdoor_area_m2"] else "0 m²")
    assert areas[4].endswith(f"→ {_pct(high['observable_fraction'])}")
    assert report["free_space"] == "inside" and s["coverage"] == 1.0
    assert row[1:] == [
        str(low["cells"]),
        f"{low['lines_at_height']} / {high['lines_at_height']}",
        _pct(low["observable_fraction"]), _pct(high["observable_fraction"]),
        _pct(high["degenerate_fraction"]),
        f"{low['median_min_eigenvalue']:.1e} / {high['median_min_eigenvalue']:.1e}".replace(
            "e+0", "e")]
    assert report["sensor"]["max_range"] == 10.0 and report["resolution"] == 0.25
    if name == "barcelona-pavilion":  # "the pavilion at 2.0 m: 20 % of the floor"
        assert_doc_says("docs/audit.md", f"{round(100 * high['degenerate_fraction'])} % of the floor")
    assert len(report["worst_cells"]) == 10


def test_audit_defaults_quoted_in_audit_md(tmp_path):
    from lfcs.audit.observability import AuditOptions
    from lfcs.audit.sensor import SensorModel

    out = tmp_path / "a.json"
    result = run_cli("audit", ROOT / "maps" / "office-segments.json", "--json", out, "-q")
    assert result.code == 0, result
    report = json.loads(out.read_text())
    sensor = SensorModel()
    assert (sensor.height, sensor.fov_deg, sensor.resolution_deg, sensor.max_range) \
        == (2.0, 360.0, 0.5, 10.0)
    assert report["summary"]["height"] == 2.0
    assert {k: report["sensor"][k] for k in ("fov_deg", "resolution_deg", "max_range")} \
        == {"fov_deg": 360.0, "resolution_deg": 0.5, "max_range": 10.0}
    assert report["resolution"] == 0.25
    prior = report["options"]["prior_std"]
    assert prior[:2] == [0.5, 0.5] and round(math.degrees(prior[2]), 9) == 10
    assert_doc_says("docs/audit.md", "P₀ = diag(0.5 m, 0.5 m, 10°)²")
    import inspect

    from lfcs.audit import audit
    assert inspect.signature(audit).parameters["resolution"].default == 0.25
    options = AuditOptions()
    assert (options.min_points, options.min_angle_deg) == (5, 15.0)
    assert_doc_says("docs/audit.md", "Defaults: height 2.0 m, cells of 0.25 m, a 360° sensor with "
                    "0.5° beams and 10 m range", "`min_points` = 5", "(15°;",
                    "the 10 worst cells")


# --- docs/unevenness.md ------------------------------------------------------------------

@pytest.fixture(scope="module")
def leg_tracker(tmp_path_factory):
    scans = shared_file("scans/leg-tracker-people.scans.txt.gz")
    tmp = tmp_path_factory.mktemp("u")
    docs = {}
    for key, args in (("whole", []), ("w32", ["--window", "32"])):
        out = tmp / f"{key}.json"
        result = run_cli("unevenness", scans, "--json", out, *args)
        assert result.code == 0, result
        docs[key] = (json.loads(out.read_text())["inputs"][0], result.out)
    return docs


@pytest.mark.realdata
def test_leg_tracker_table_of_unevenness_md(leg_tracker):
    for key, label in (("whole", "whole scan"), ("w32", "`--window 32`")):
        record, printed = leg_tracker[key]
        s = record["summary"]
        [row] = md_rows("docs/unevenness.md", label)
        variance = f"{s['U']['variance']:.3f}"
        if key == "whole":
            variance += f" (std {s['U']['std']:.3f})"
        assert row[1:] == [f"{s['U']['mean']:.3f}", variance, f"{s['Rq']['mean']:.3f} m"]
        # the command prints the same figures (4 decimals)
        assert f"{s['U']['mean']:.4f}" in printed and f"{s['U']['variance']:.4f}" in printed


@pytest.mark.realdata
def test_leg_tracker_description_and_json_example_of_unevenness_md(leg_tracker):
    record, _ = leg_tracker["whole"]
    scans = record["scans"]
    t = np.array([s["t"] for s in scans])
    U = np.array([np.nan if s["U"] is None else s["U"] for s in scans])
    s = record["summary"]["U"]
    n_beams = {len(line.split()) - 6 for line in _first_lines(
        shared_file("scans/leg-tracker-people.scans.txt.gz"), 5) if not line.startswith("#")}
    assert (s["count"], n_beams, round(t[-1] - t[0])) == (1265, {512}, 126)
    assert_doc_says("docs/unevenness.md", "1265 scans × 512 beams over 126 s")
    example = (f'"U": {{"mean": {s["mean"]:.2f}, "variance": {s["variance"]:.3f}, '
               f'"std": {s["std"]:.3f}, "count": {s["count"]}}}')
    assert_doc_says("docs/unevenness.md", example,
                    f'"t": {scans[0]["t"]}, "U": {scans[0]["U"]:.2f}')
    t0 = t - t[0]
    quiet = np.concatenate([U[t0 < 8], U[t0 > t0[-1] - 10]])
    lo, hi = np.percentile(quiet, [10, 90])
    peak = np.nanmax(U)
    assert_doc_says("docs/unevenness.md",
                    f"U sits at {lo:.1f}-{hi:.1f} (10th-90th percentile) while nobody is in view",
                    f"up to {peak:.1f}")


def _first_lines(path, n):
    import gzip

    with gzip.open(path, "rt") as f:
        return [next(f) for _ in range(n)]


def test_unevenness_defaults_quoted_in_unevenness_md():
    import inspect

    from lfcs.scans.unevenness import scan_indicators

    p = inspect.signature(scan_indicators).parameters
    assert (p["parts"].default, p["min_chord"].default, p["hsc_level"].default) == (5, 1e-3, 0.0)
    assert_doc_says("docs/unevenness.md", "`parts = 5`", "(default 1 mm)", "(default 0 m")


# --- docs/correcting-power.md ---------------------------------------------------------------

def _cp(tmp_path, *args):
    out = tmp_path / "cp.json"
    result = run_cli("paper", "correcting-power", "--json", out, "-q", *args)
    assert result.code == 0, result
    return json.loads(out.read_text())


def _deviations(doc):
    """T2 all, T2 band (columns 4-2..12-2, eps <= 6 m), T3, mean dev T2, T3, RMS (all cells)."""
    t2v, t2p = np.array(doc["table2"]["values"]), np.array(doc["table2"]["paper"])
    t3v, t3p = np.array(doc["table3"]["values"]), np.array(doc["table3"]["paper"])
    band = [doc["table2"]["columns"].index(c) for c in ("4-2", "6-2", "8-2", "10-2", "12-2")]
    rows = [i for i, eps in enumerate(doc["table2"]["rows"]) if eps <= 6]
    d2, d3 = t2v - t2p, t3v - t3p
    every = np.concatenate([d2.ravel(), d3.ravel()])
    return {"all": np.abs(d2).max(), "band": np.abs(d2[np.ix_(rows, band)]).max(),
            "t3": np.abs(d3).max(), "mean2": d2.mean(), "mean3": d3.mean(),
            "rms": math.sqrt(np.mean(every ** 2)), "cells": every.size}


def test_recomputed_tables_of_correcting_power_md(tmp_path):
    doc = _cp(tmp_path)
    text = (ROOT / "docs" / "correcting-power.md").read_text()
    for name, title in (("table2", "**Table 2**"), ("table3", "**Table 3**")):
        table = doc[name]
        section = text.split(title, 1)[1]
        assert f"max |deviation| {table['max_abs_deviation']:.3f})" in section.splitlines()[0]
        for eps, ours, paper in zip(table["rows"], table["values"], table["paper"]):
            [row] = md_rows("docs/correcting-power.md", f"{eps} m")[0 if name == "table2" else 1:][:1]
            assert row[1:] == [f"{v:.2f} ({p:.2f})" for v, p in zip(ours, paper)], (name, eps)
    assert doc["setup"]["samples"] == 11
    assert 11 * 11 * 7 == 847
    assert_doc_says("docs/correcting-power.md", "That is 847 triplets per cell")


FORMULATIONS = [  # label in the table, options
    ("**Eq. 16 at the centre**", []),
    ("Eq. 16 at the centre", ["--measure", "area"]),
    ("exact, at the origin", ["--formulation", "origin"]),
    ("exact, at the origin", ["--formulation", "origin", "--measure", "area"]),
]


@pytest.mark.parametrize("label, args", FORMULATIONS)
def test_formulation_rows_of_correcting_power_md(tmp_path, label, args):
    d = _deviations(_cp(tmp_path, *args))
    measure = "area" if "area" in args else "det"
    rows = [r for r in md_rows("docs/correcting-power.md", label) if minus(r[1]).startswith(measure)]
    assert len(rows) == 1, rows
    cells = [minus(c) for c in rows[0][2:]]
    assert cells == [f"{d['all']:.3f}", f"{d['band']:.3f}", f"{d['t3']:.3f}",
                     f"{d['mean2']:+.3f} / {d['mean3']:+.3f}"]


SAMPLINGS = [("5 × 5 × 7", 5, 7), ("11 × 11 × 7", 11, 7), ("21 × 21 × 7", 21, 7),
             ("21 × 21 × 13", 21, 13),
             pytest.param("41 × 41 × 25", 41, 25, marks=pytest.mark.slow)]  # 9-22 s wall


@pytest.mark.parametrize("label, samples, fractions", SAMPLINGS)
def test_sampling_rows_of_correcting_power_md(tmp_path, label, samples, fractions):
    d = _deviations(_cp(tmp_path, "--samples", str(samples), "--fractions", str(fractions)))
    rows = [r for r in (ROOT / "docs" / "correcting-power.md").read_text().splitlines()
            if r.startswith("|") and minus(r.split("|")[1]).startswith(label)]
    assert len(rows) == 1, label
    cells = [minus(c) for c in rows[0].strip().strip("|").split("|")[1:]]
    assert cells == [f"{d['all']:.3f}", f"{d['band']:.3f}", f"{d['t3']:.3f}"]


NOISE_ROWS = ["0.125", "0.0625", "0.050", "0.0455", "0.0417", "0.0357"]


@pytest.mark.parametrize("bearing", NOISE_ROWS)
def test_noise_ratio_rows_of_correcting_power_md(tmp_path, bearing):
    d = _deviations(_cp(tmp_path, "--sigma-bearing-deg", bearing))
    assert d["cells"] == 105
    ratio = 0.026 / math.radians(float(bearing))
    lines = [l for l in (ROOT / "docs" / "correcting-power.md").read_text().splitlines()
             if l.startswith("|") and f"| {bearing}°" in l.replace("**", "")]
    assert len(lines) == 1, bearing
    cells = [minus(c) for c in lines[0].strip().strip("|").split("|")]
    assert cells[0] == f"{ratio:.1f} m" + (" (stated)" if bearing == "0.125" else "")
    assert cells[2:] == [f"{d['all']:.3f}", f"{d['t3']:.3f}", f"{d['rms']:.3f}"]


def test_noise_ratio_figures_of_correcting_power_md():
    stated = 0.026 / math.radians(0.125)
    assert f"{stated:.1f}" == "11.9"
    best = 0.026 / math.radians(0.0455)
    factor = best / stated
    assert f"{factor:.2f}" == "2.75" and round(0.026 * factor * 1000) == 71
    assert_doc_says("docs/correcting-power.md", "gives 11.9 m",
                    "about 2.75× less bearing noise", "σ_d ≈ 71 mm at σ_φ = 0.125°",
                    "σ_φ ≈ 0.045° at 26 mm", "--sigma-bearing-deg 0.0455`")


def test_triplets_above_one_of_correcting_power_md():
    from lfcs.paper.correcting_power import triplet_ratios

    fr, lat = np.linspace(0.2, 0.8, 7), np.linspace(-5, 5, 11)
    above = {}
    for rho in (2.0, 4.0, 6.0, 8.0, 10.0, 12.0):
        for length in (2.0, 4.0, 6.0, 8.0, 10.0):
            g = np.meshgrid(np.linspace(1, rho, 11), lat, fr, indexing="ij")
            above[rho, length] = float(np.mean(triplet_ratios(rho, g[0], length, g[1], g[2]) > 1))
    assert all(v == 0 for (rho, _), v in above.items() if rho >= 4)
    assert above[2.0, 2.0] == 0 and all(above[2.0, L] > 0 for L in (4.0, 6.0, 8.0, 10.0))
    assert max(above.values()) == above[2.0, 10.0]
    assert_doc_says("docs/correcting-power.md",
                    f"(up to {round(100 * above[2.0, 10.0])} % of the triplets at ε = 10 m)")


def test_table3_cells_above_the_paper_of_correcting_power_md(tmp_path):
    table = _cp(tmp_path)["table3"]
    d = np.array(table["values"]) - table["paper"]
    share = np.mean((np.round(d, 2) >= 0.02) & (np.round(d, 2) <= 0.03))
    assert share > 0.5, share
    assert_doc_says("docs/correcting-power.md",
                    "Most cells are 0.02-0.03 above the paper")


# --- docs/extraction.md ------------------------------------------------------------------

@pytest.mark.realdata
def test_json_example_of_extraction_md(tmp_path):
    out = tmp_path / "l.json"
    result = run_cli("extract", shared_file("logs/intel.clf.gz"), "--json", out, "--limit", "1",
                     "-q")
    assert result.code == 0, result
    scan = json.loads(out.read_text())["scans"][0]
    line = scan["lines"][0]
    (a, b), (_, c) = line["covariance"]
    example = (f'{{"t": {scan["t"]}, "lines": [ {{"rho": {line["rho"]:.3f}, '
               f'"alpha": {line["alpha"]:.3f}, "covariance": [[{a:.2e}, {b:.1e}], '
               f'[{b:.1e}, {c:.1e}]], "n_points": {line["n_points"]}, '
               f'"start": [{line["start"][0]:.4f}, {line["start"][1]:.4f}], '
               f'"end": [{line["end"][0]:.4f}, {line["end"][1]:.4f}]}}]}}]}}')
    assert_doc_says("docs/extraction.md", example.replace("e-06", "e-06"))


@pytest.mark.realdata
def test_intel_line_statistics_of_extraction_md():
    """Lines per scan and points per line over the whole intel log, as bench_extract counts."""
    from lfcs.io.logs.carmen import iter_carmen
    from lfcs.scans.extract import SplitMergeParams, extract_lines
    from lfcs.scans.scan import ScanEvent

    params = SplitMergeParams()
    n, pts = [], []
    for event in iter_carmen(shared_file("logs/intel.clf.gz")):
        if isinstance(event, ScanEvent):
            lines = extract_lines(event.scan, params)
            n.append(len(lines))
            pts.extend(lines.n_points)
    n, pts = np.array(n), np.array(pts)
    assert_doc_says(
        "docs/extraction.md",
        f"intel, all {len(n):,} x 180 beams",
        f"{n.mean():.2f} (median {np.median(n):.0f}, {n.min()}-{n.max()})",
        f"the {n.sum():,} lines have {pts.mean():.1f} points on average "
        f"(median {np.median(pts):.0f}, {pts.min()}-{pts.max()})")


def test_synthetic_room_lines_of_extraction_md():
    import importlib.util

    from lfcs.scans.extract import SplitMergeParams, extract_lines

    spec = importlib.util.spec_from_file_location("bench_extract",
                                                  ROOT / "benchmarks" / "bench_extract.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    for beams, label in ((360, "synthetic 360° room, 360 beams"),
                         (1080, "synthetic 360° room, 1,080 beams")):
        scans = bench.synthetic_room(beams)
        mean = np.mean([len(extract_lines(s, SplitMergeParams())) for s in scans])
        [row] = md_rows("docs/extraction.md", label)
        assert row[-1] == f"{mean:.1f}", (label, mean)


def test_extractor_defaults_of_extraction_md():
    from lfcs.gating import chi2_quantile
    from lfcs.scans.extract import SplitMergeParams

    p = SplitMergeParams()
    assert (p.range_min, p.range_max, p.remove_isolated, p.gap_distance, p.gap_incidence_deg,
            p.split_distance, p.split_sigmas, p.min_points, p.min_length, p.merge_probability,
            p.fit_iterations) == (0.02, 40, True, 0.10, 10, 0.06, 4, 6, 0.25, 0.99, 2)
    assert f"{chi2_quantile(p.merge_probability, 2):.2f}" == "9.21"
    assert_doc_says("docs/extraction.md", "| `range_min`, `range_max` | 0.02, 40 m |",
                    "| `gap_distance`, `gap_incidence_deg` | 0.10 m, 10° |",
                    "| `split_distance`, `split_sigmas` | 0.06 m, 4 |",
                    "| `min_points`, `min_length` | 6, 0.25 m |",
                    "| `merge_probability` | 0.99 | step 7 (gate 9.21) |",
                    "| `fit_iterations` | 2 |")


# --- docs/localization.md ----------------------------------------------------------------

def test_nees_band_of_localization_md():
    from lfcs.gating import chi2_quantile

    M = 10
    lo, hi = chi2_quantile(0.025, 3 * M) / M, chi2_quantile(0.975, 3 * M) / M
    assert_doc_says("docs/localization.md", f"= [{lo:.2f}, {hi:.2f}]", f"M = {M} Monte Carlo")


def test_real_log_counts_of_localization_md():
    """The counts quoted are the ones tests/test_cli_run.py asserts on the real logs."""
    import test_cli_run

    [mark] = [m for m in test_cli_run.test_real_logs_read_every_scan_and_odometry_message.pytestmark
              if m.name == "parametrize"]
    counts = {log.split("/")[-1]: (scans, odom) for log, scans, odom in mark.args[1]}
    assert counts["intel.clf.gz"] == counts["intel.bag"]
    assert_doc_says("docs/localization.md", *(f"`{name}` {s} scans / {o} odometry messages"
                                              if name == "intel.clf.gz" else f"`{name}` {s} / {o}"
                                              for name, (s, o) in counts.items()))
    s, o = counts["intel.bag"]
    assert_doc_says("docs/plugins.md", f"{s:,} scans and {o:,} odometry messages")


def test_pipeline_defaults_of_localization_md():
    from lfcs.localization.config import PipelineConfig

    c = PipelineConfig().model_dump()
    assert c["matcher"]["name"] == "jcbb" and c["motion"]["name"] == "odometry"
    assert c["extractor"]["name"] == "split-and-merge" and c["gate"]["name"] == "chi2"
    assert [f["name"] for f in c["filters"]] == ["range-gate"]
    assert c["ekf"]["update"] == "sequential"
    assert list(np.ravel(c["ekf"]["initial_covariance"])) == [0.25, 0.25, 0.07]
    assert (c["sensor"]["x"], c["sensor"]["y"], c["sensor"]["theta"]) == (0, 0, 0)
    assert {k: c["monitor"][k] for k in ("probability", "consecutive", "count_unmatched",
                                         "min_extracted")} \
        == {"probability": 0.999, "consecutive": 10, "count_unmatched": True, "min_extracted": 2}
    assert c["log"]["on_time_backwards"] == "skip"


# --- docs/dxf-import.md ------------------------------------------------------------------

PLAUSIBILITY = [("ceco-house", None, "`ceco-house.dxf`"),
                ("barcelona-pavilion", None, "`barcelona-pavilion.dxf`"),
                ("hal9k-hackerspace", None, "`hal9k-hackerspace.dxf`"),
                ("hal9k-hackerspace", "m", "`hal9k-hackerspace.dxf --units m`")]


@pytest.mark.realdata
@pytest.mark.parametrize("name, units, label", PLAUSIBILITY)
def test_plausibility_rows_of_dxf_import_md(name, units, label):
    from lfcs.io.plans.dxf_reader import read_dxf_plan
    from lfcs.mapping.plan import PlanReadOptions
    from lfcs.mapping.plausibility import check_units

    plan = read_dxf_plan(shared_file(f"dxf/{name}.dxf"), PlanReadOptions(units=units))
    r = check_units(plan)
    [row] = md_rows("docs/dxf-import.md", label)
    w, h = r.size
    big = w > 100  # the wrong unit: whole metres
    assert row[1].startswith(plan.units)
    assert row[2] == (f"{w:.0f} × {h:.0f} m" if big else f"{w:.1f} × {h:.1f} m")
    if r.wall_thickness is None:
        assert row[3].startswith("not measurable")
    elif big:
        assert row[3] == f"{r.wall_thickness:.0f} m"
    else:
        assert row[3] == f"{r.wall_thickness:.2f} m ({r.wall_pairs} pairs)"
    assert row[4] == (f"{r.door_width:.0f} m" if big
                      else f"{r.door_width:.2f} m ({r.doors} swings)")
    assert row[5].startswith("plausible" if r.plausible else f"implausible, likely `{r.likely_unit}`")


@pytest.mark.realdata
def test_counts_example_of_dxf_import_md():
    from lfcs.io.plans.dxf_reader import read_dxf_plan
    from lfcs.mapping.plan import PlanReadOptions

    counts = read_dxf_plan(shared_file("dxf/ceco-house.dxf"), PlanReadOptions()).counts
    text = (ROOT / "docs" / "dxf-import.md").read_text()
    block = text.split("`Plan.counts` tells what was read", 1)[1].split("```python", 1)[1]
    block = re.sub(r"#.*", "", block.split("```", 1)[0])
    assert eval(block) == counts  # the literal dict of the document


def test_curve_defaults_of_dxf_import_md():
    from lfcs.io.plans.dxf_curves import MAX_ARC_STEP
    from lfcs.mapping.plan import PlanReadOptions

    assert PlanReadOptions().sagitta == 0.01 and math.degrees(MAX_ARC_STEP) == 22.5
    assert_doc_says("docs/dxf-import.md", "default 0.01 m (1 cm)", "more than 22.5°")


# --- docs/plugins.md --------------------------------------------------------------------

def test_synthetic_linemap_of_plugins_md():
    from lfcs.testing import synthetic_linemap

    x0, y0, x1, y1 = synthetic_linemap().extents()
    assert (round(x1 - x0), round(y1 - y0)) == (10, 8)
    assert_doc_says("docs/plugins.md", "(a 10 m × 8 m room with a pillar)")


def test_line_fit_consistency_figures_of_extraction_md():
    """The simulation of tests/test_linefit.py (2,000 lines, seed 2024), its printed figures."""
    from test_linefit import _simulate_lines

    from lfcs.gating import chi2_interval
    from lfcs.geometry import angle_diff
    from lfcs.noise import PolarNoise
    from lfcs.scans.linefit import fit_lines

    n = 2000
    pts, covs, offsets, truth = _simulate_lines(np.random.default_rng(2024), n, PolarNoise())
    rho, alpha, cov = fit_lines(pts, covs, offsets)
    err = np.column_stack([rho - truth[:, 0], angle_diff(alpha, truth[:, 1])])
    nees = np.einsum("ni,nij,nj->n", err, np.linalg.inv(cov), err)
    lo, hi = chi2_interval(0.95, 2 * n)
    z = err / np.sqrt(np.stack([cov[:, 0, 0], cov[:, 1, 1]], 1))
    means = [f"{m:.3f}".replace("-", "−") for m in z.mean(0)]
    assert_doc_says("docs/extraction.md", "2,000 lines (seed 2024)",
                    f"Mean NEES of `(rho, alpha)`: **{nees.mean():.3f}**",
                    f"**[{lo / n:.3f}, {hi / n:.3f}]**",
                    f"means {means[0]} (rho) and {means[1]} (alpha)",
                    f"(3/√N = {3 / math.sqrt(n):.3f})",
                    f"standard deviations {z.std(0)[0]:.3f} and {z.std(0)[1]:.3f}")


def test_pipeline_nees_figures_of_localization_md():
    """The Monte Carlo runs of tests/test_pipeline.py (M = 10), the measured mean and share."""
    import test_pipeline as tp

    from lfcs.gating import chi2_quantile
    from lfcs.plugins.manager import load_registries

    registries, runs, nees = load_registries(), 10, []
    for seed in range(runs):
        rng, events, truth = tp.simulate(seed)
        start = truth[0] + rng.multivariate_normal(np.zeros(3), tp.P0)
        recs = list(tp.make_pipeline(registries).run(events, initial_pose=start,
                                                     initial_cov=tp.P0))
        err = tp.errors(recs, truth)
        nees.append([e @ np.linalg.solve(r.cov, e) for e, r in zip(err, recs)])
    eps = np.array(nees).mean(axis=0)[5:]
    lo, hi = chi2_quantile(0.025, 3 * runs) / runs, chi2_quantile(0.975, 3 * runs) / runs
    inside = np.mean((eps >= lo) & (eps <= hi))
    assert_doc_says("docs/localization.md",
                    f"(measured: mean ≈ {eps.mean():.1f}, {round(100 * inside)} % inside)")
    assert np.allclose(np.sqrt(np.diag(tp.P0)), [0.3, 0.3, 0.1])
    assert_doc_says("docs/localization.md", "from an initial error of ~0.3 m / 0.1 rad")


def test_plugin_listing_of_plugins_md():
    result = run_cli("plugins")
    assert result.code == 0, result
    printed = {" ".join(line.split()) for line in result.out.splitlines()}
    text = (ROOT / "docs" / "plugins.md").read_text()
    block = text.split("lfcs plugins\n```", 1)[1].split("```", 2)[1]
    rows = [" ".join(line.split()) for line in block.strip().splitlines()]
    builtin = [r for r in rows if "lfcs-ransac" not in r]  # the sample plugin is installed apart
    assert builtin and set(builtin) == {r for r in printed if r and "lfcs-ransac" not in r}


@pytest.mark.realdata
def test_hal9k_extent_note_of_dxf_import_md():
    """The data README's 8.1 m includes text below the plan; the geometry spans 7.0 m."""
    from lfcs.io.plans.dxf_reader import read_dxf_plan
    from lfcs.mapping.plan import PlanReadOptions

    readme = " ".join(shared_file("README.md").read_text().split())
    assert "23.8 x 8.1 m" in readme
    plan = read_dxf_plan(shared_file("dxf/hal9k-hackerspace.dxf"), PlanReadOptions())
    height = np.ptp(plan.segments[..., 1])
    assert_doc_says("docs/dxf-import.md", "The data README's 8.1 m for hal9k",
                    f"the geometry spans {height:.1f} m")


# --- docs/simulation.md ------------------------------------------------------------------

def test_soak_bands_of_simulation_md():
    """The NEES bands quoted for the soak (72,000 scans) and its shortened test (2,000).

    The soak's own figures take minutes (``benchmarks/soak.py``); ``tests/test_soak.py``
    asserts the shortened run's claims."""
    from lfcs.localization.motion.fit import nees_band

    (lo, hi), (lo2, hi2) = nees_band(72000), nees_band(2000)
    assert_doc_says("docs/simulation.md", f"95 % band [{lo:.3f}, {hi:.3f}]: inside",
                    f"NEES in its band [{lo2:.3f}, {hi2:.3f}]", "runs 2,000 scans (seed 1")
    import test_soak

    assert "soak(2000, seed=1)" in open(test_soak.__file__).read()


@pytest.mark.slow
def test_clearance_figures_of_the_l_sample_in_audit_md(tmp_path):
    """docs/audit.md: the L sample's floor, audited with and without the robot's clearance."""
    from test_maps_generate import load_generator

    gen = load_generator()
    floor = sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in gen.L_ROOMS.values())
    got = {}
    for clearance in ("0", "0.25"):
        out = tmp_path / f"a{clearance}.json"
        result = run_cli("audit", ROOT / "maps" / "l-office.dxf", "--layer-config",
                         ROOT / "maps" / "l-office-layers.toml", "--clearance", clearance,
                         "--json", out, "-q")
        assert result.code == 0, result
        s = json.loads(out.read_text())["summary"]
        assert s["coverage"] == 1.0
        got[clearance] = s
    zero, robot = got["0"], got["0.25"]
    assert_doc_says(
        "docs/audit.md", f"hold {floor:.1f} m² of floor",
        f"`--clearance 0` audits {zero['audited_area_m2']:.1f} m² ({zero['cells']:,} cells, "
        f"{100 * zero['audited_area_m2'] / floor:.1f} % of the floor)",
        f"audits {robot['audited_area_m2']:.1f} m² ({robot['cells']:,} cells, "
        f"{100 * robot['audited_area_m2'] / floor:.1f} % of the floor)",
        f"the {zero['audited_area_m2'] - robot['audited_area_m2']:.0f} m² between")
