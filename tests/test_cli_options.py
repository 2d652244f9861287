"""Finite option types (lfcs.cli.options.FiniteFloat) on every numeric option: issue #14 cases."""

import math

import click
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lfcs.cli.options import FiniteFloat, finite_floats
from lfcs.testing.contract import check_contract, room_log, room_map


def test_finite_float_known_answers():
    t = FiniteFloat(0, 10, min_open=True, unit="m")
    assert t.convert("2.5", None, None) == 2.5 and t.convert(10.0, None, None) == 10.0
    for bad, needle in (("nan", "not a finite"), ("inf", "not a finite"), ("-inf", "not a finite"),
                        ("0", "out of range (0 m < x <= 10 m)"), ("10.5", "out of range"),
                        ("1e400", "not a finite"), ("x", "not a number"), (math.nan, "finite")):
        with pytest.raises(click.BadParameter, match=needle.replace("(", r"\(").replace(")", r"\)")):
            t.convert(bad, None, None)
    assert finite_floats("1, 2.5", "--heights") == [1.0, 2.5]
    with pytest.raises(click.BadParameter, match="2 values for 3"):
        finite_floats("1,2", "--heights", count=3)


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_finite_float_accepts_exactly_the_finite_values_in_range(x):
    t = FiniteFloat(-1.0, 1.0)
    ok = math.isfinite(x) and -1.0 <= x <= 1.0
    try:
        assert t.convert(repr(x), None, None) == x and ok
    except click.BadParameter:
        assert not ok


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("opt")
    return {"map": room_map(d / "m.json"), "log": room_log(d / "l.clf"), "dir": d}


BAD = ("nan", "inf", "-1", "1e20", "-inf")
OPTIONS = {  # option -> (command line with {map}/{log}/{out}, values that are valid)
    "--resolution": ("audit {map} --json {out}/a.json -q --resolution {v}", ()),
    "--max-range": ("audit {map} --json {out}/a.json -q --max-range {v}", ()),
    "--door-gap": ("audit {map} --json {out}/a.json -q --door-gap {v}", ("0",)),
    "--clearance": ("audit {map} --json {out}/a.json -q --clearance {v}", ("0",)),
    "--min-angle": ("audit {map} --json {out}/a.json -q --min-angle {v}", ()),
    "--margin": ("export-grid {map} --height 1 --resolution 0.1 -o {out}/g.yaml -q --margin {v}",
                 ("0",)),
    "--resolution(grid)": ("export-grid {map} --height 1 -o {out}/g.yaml -q --resolution {v}", ()),
    "--height(grid)": ("export-grid {map} --resolution 0.1 -o {out}/g.yaml -q --height {v}",
                       ("-1", "0")),
    "--dpi": ("render {map} -o {out}/r.png --dpi {v}", ()),
    "--window": ("unevenness {log} --json {out}/u.json -q --window {v}", ()),
    "--samples": ("paper correcting-power --json {out}/p.json -q --samples {v}", ()),
    "--heights": ("unevenness {log} --json {out}/u.json -q --heights {v}", ("-1", "0")),
    "--fov": ("extract {log} --json {out}/l.json -q --fov {v}", ()),
    "--compare-heights": ("audit {map} --json {out}/a.json -q --compare-heights {v} 2.0",
                          ("-1", "0")),
}
CASES = [(o, v) for o in sorted(OPTIONS) for v in BAD + ("0",) if v not in OPTIONS[o][1]]


@pytest.mark.parametrize("option,value", CASES)
def test_non_finite_and_out_of_range_options_are_one_line_errors(inputs, tmp_path, option, value):
    line, _ = OPTIONS[option]
    args = line.format(map=inputs["map"], log=inputs["log"], out=tmp_path, v=value).split()
    res = check_contract(args, [inputs["dir"]], [], expect=2)
    assert option.split("(")[0] in res.err, res
    assert list(tmp_path.iterdir()) == []


def test_compare_heights_with_a_word(inputs, tmp_path):
    res = check_contract(["audit", inputs["map"], "--json", tmp_path / "a.json",
                          "--compare-heights", "x", "2.0"], [inputs["dir"]], [], expect=2)
    assert "--compare-heights" in res.err and "'x' is not a number" in res.err


def test_pipeline_config_with_an_overflowing_number(inputs, tmp_path):
    cfg = tmp_path / "p.toml"
    cfg.write_text("[motion]\nname = \"diff-drive\"\n[motion.params]\nalpha2 = 1e400\n")
    res = check_contract(["run", "--map", inputs["map"], "--log", inputs["log"], "--config", cfg,
                          "--out", tmp_path / "t.csv"], [inputs["dir"], cfg],
                         [tmp_path / "t.csv"], expect=2)
    assert str(cfg) in res.err and "alpha2" in res.err, res
