"""lfcs report --signoff: the sign-off section (known answers from a real lfcs signoff run),
escaping, the best height and why, warnings, the bad-input contract."""

from __future__ import annotations

import hashlib
import html
import json
import re

import pytest

from lfcs.report.inputs import read_signoff_input
from lfcs.report.signoff import signoff_section
from lfcs.testing.contract import check_contract, room_map, run_inprocess

EVIL = '<script>alert("x")</script><img src=https://evil.example/p.png onerror=alert(1)>'


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """An audit and a sign-off (two heights, two crowds, one 2 s walk) of the room."""
    d = tmp_path_factory.mktemp("signoff-report")
    m = room_map(d / "room.json")
    audit, signoff = d / "audit.json", d / "signoff.json"
    res = run_inprocess("audit", m, "--compare-heights", "0.3", "2.0", "--resolution", "0.5",
                        "--json", audit, "-q")
    assert res.code == 0, res
    res = run_inprocess("signoff", m, "--heights", "0.3,2.0", "--people", "0,3", "--seconds",
                        "2", "--runs", "1", "--json", signoff, "-q")
    assert res.code == 0, res
    return {"dir": d, "map": m, "audit": audit, "signoff": signoff}


def _report(inputs, out, *signoffs):
    args = ["report", "--audit", inputs["audit"]]
    for s in signoffs:
        args += ["--signoff", s]
    check_contract([*args, "-o", out], [inputs["dir"]], [out], expect=0)
    return out.read_text("utf-8")


@pytest.fixture(scope="module")
def text(inputs):
    return _report(inputs, inputs["dir"] / "r.html", inputs["signoff"])


def _g(value, digits=3):
    return f"{value:.{digits}g}"


def test_the_table_shows_every_row_of_the_signoff(inputs, text):
    doc = json.loads(inputs["signoff"].read_text())
    assert doc["version"] == 2 and doc["command"][:2] == ["lfcs", "signoff"]
    assert len(doc["rows"]) == 4
    section = text[text.index('<section id="signoff">'):]
    section = section[:section.index("</section>")]
    for r in doc["rows"]:
        cells = [f"{r['height_m']:g} m", str(r["people"]), _g(r["people_per_100m2"]),
                 str(r["runs"]), str(r["scans"]), _g(r["mean_position_m"]) + " m",
                 _g(r["max_position_m"]) + " m", _g(r["mean_heading_deg"]) + "°",
                 _g(r["max_heading_deg"]) + "°", _g(r["matched_per_scan"]),
                 _g(r["lost_s"], 4) + " s", _g(r["off_s"], 4) + " s"]
        row = "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>"
        assert row in section, (row, section)
    assert section.count("<tr><td>") == 4
    assert '<figure id="signoff-1"><img src="data:image/png;base64,' in section
    assert "Sign-off: height × crowd" in text and 'href="#signoff"' in text


def test_the_best_height_and_why(inputs, text):
    doc = json.loads(inputs["signoff"].read_text())
    best = doc["best_height_m"]
    assert best in (0.3, 2.0)
    densest = [r for r in doc["rows"] if r["people"] == 3]
    pick = min(densest, key=lambda r: (r["off_fraction"], r["mean_position_m"]))
    assert pick["height_m"] == best  # the file's choice is the sign-off's rule
    assert (f"Best height: {best:g} m. In the densest crowd (3 people, "
            f"{_g(pick['people_per_100m2'])} per 100 m²)") in text
    assert f"mean position error of {_g(pick['mean_position_m'])} m" in text
    other = next(r for r in densest if r is not pick)
    assert f"{other['height_m']:g} m: off " in text
    assert "Warning: at" not in text  # no lost or off time in this walk


def test_the_command_and_hash_are_in_the_inputs_table(inputs, text):
    digest = hashlib.sha256(inputs["signoff"].read_bytes()).hexdigest()
    prov = text[text.index('<section id="provenance">'):]
    cmd = " ".join(["lfcs", "signoff", str(inputs["map"]), "--heights", "0.3,2.0", "--people",
                    "0,3", "--seconds", "2", "--runs", "1", "--json", str(inputs["signoff"]),
                    "-q"])
    assert "<td>signoff</td>" in prov and digest in prov
    assert html.escape(cmd) in prov


def test_lost_and_off_rows_are_warned_and_marked(inputs, tmp_path):
    doc = json.loads(inputs["signoff"].read_text())
    row = next(r for r in doc["rows"] if r["height_m"] == 0.3 and r["people"] == 3)
    row.update(lost_s=1.25, off_s=0.75, off_fraction=0.3333, mean_position_m=0.8)
    bad = tmp_path / "lost.json"
    bad.write_text(json.dumps(doc))
    model, src = read_signoff_input(bad)
    section = signoff_section([(src, model)])
    (fig,) = section.figures
    line = next(x for x in fig.data["lines"] if x["height"] == 0.3)
    assert line["off"] == [False, True] and line["lost"] == [False, True]
    assert line["mean"][1] == 0.8
    from lfcs.report.figures import figure_png

    assert figure_png(fig, 40).startswith(b"\x89PNG")
    warn = [p for p in section.paragraphs if p.startswith("Warning")]
    assert warn == ["Warning: at 0.3 m with 3 people the filter was lost for 1.25 s and off "
                    "by more than 0.5 m for 0.75 s (33.3 % of 9 scans)."]


def test_everything_from_the_signoff_is_escaped(inputs, tmp_path):
    doc = json.loads(inputs["signoff"].read_text())
    doc["setup"]["map"] = EVIL
    doc["setup"]["laser"] = EVIL
    doc["command"] = ["lfcs", "signoff", EVIL]
    doc["lfcs_version"] = EVIL
    evil = tmp_path / "so <b>&amp;.json"
    evil.write_text(json.dumps(doc))
    (tmp_path / "audit.json").write_bytes(inputs["audit"].read_bytes())
    out = tmp_path / "r.html"
    check_contract(["report", "--audit", tmp_path / "audit.json", "--signoff", evil, "-o", out],
                   [tmp_path], [out], expect=0)
    text = out.read_text()
    assert "<script" not in text and "<b>" not in text and "onerror=alert(1)>" not in text
    assert text.count(html.escape(EVIL)) == text.count("evil.example") >= 5
    assert html.escape("so <b>&amp;.json") in text
    assert all(s.startswith("data:image/png;base64,") for s in re.findall(r'\ssrc="([^"]*)"',
                                                                           text))


def _mutate(doc, case):
    if case == "version 1":
        doc["version"] = 1
        del doc["command"], doc["lfcs_version"]
    elif case == "a missing row":
        doc["rows"].pop()
    elif case == "a repeated row":
        doc["rows"][1] = doc["rows"][0]
    elif case == "a row without scans":
        doc["rows"][0]["scans"] = 0
    elif case == "a best height not simulated":
        doc["best_height_m"] = 7.5
    elif case == "a negative error":
        doc["rows"][0]["mean_position_m"] = -1.0
    return json.dumps(doc)


@pytest.mark.parametrize("case, needle", [
    ("truncated", "invalid JSON"),
    ("NaN", "NaN"),
    ("version 1", "lfcs-signoff report version 1; lfcs report reads version 2 (re-run lfcs "
                  "signoff to write it)"),
    ("an audit", "not an lfcs-signoff report"),
    ("a missing row", "rows are not one per height and crowd"),
    ("a repeated row", "rows repeat a height and crowd"),
    ("a row without scans", "a row has no scans"),
    ("a best height not simulated", "best_height_m 7.5 is not one of setup.heights_m"),
    ("a negative error", "mean_position_m"),
    ("too many scans", "LFCS_MAX_SIM_SCANS"),
    ("missing", "no such file"),
])
def test_bad_signoffs_are_one_line_naming_the_file(inputs, tmp_path, monkeypatch, case, needle):
    text = inputs["signoff"].read_text()
    bad = tmp_path / "s.json"
    if case == "truncated":
        bad.write_text(text[: len(text) // 2])
    elif case == "NaN":
        bad.write_text(re.sub(r'"mean_position_m": [0-9.e-]+', '"mean_position_m": NaN', text,
                              count=1))
    elif case == "an audit":
        bad.write_bytes(inputs["audit"].read_bytes())
    elif case == "too many scans":
        monkeypatch.setenv("LFCS_MAX_SIM_SCANS", "20")
        bad.write_text(text)
    elif case != "missing":
        bad.write_text(_mutate(json.loads(text), case))
    out = tmp_path / "r.html"
    res = check_contract(["report", "--audit", inputs["audit"], "--signoff", bad, "-o", out],
                         [inputs["dir"], tmp_path], [out], expect=2)
    assert needle in res.err and str(bad) in res.err, res


def test_an_output_that_is_the_signoff_is_refused(inputs):
    res = check_contract(["report", "--audit", inputs["audit"], "--signoff", inputs["signoff"],
                          "-o", inputs["signoff"]], [inputs["dir"]], [], expect=2)
    assert "overwrite the input" in res.err and str(inputs["signoff"]) in res.err


def test_two_signoffs_give_two_tables_and_figures(inputs, tmp_path):
    other = tmp_path / "one-height.json"
    res = run_inprocess("signoff", inputs["map"], "--heights", "1.0", "--people", "2",
                        "--seconds", "1", "--runs", "1", "--json", other, "-q")
    assert res.code == 0, res
    text = _report(inputs, tmp_path / "r.html", inputs["signoff"], other)
    assert re.findall(r'<figure id="(signoff-\d)"', text) == ["signoff-1", "signoff-2"]
    assert text.count("<caption>Sign-off per height and crowd") == 2
    assert "Best height: 1 m. In the densest crowd (2 people" in text
    assert "(other heights" in text.split("Best height: 1 m.")[0]  # only the first has others
