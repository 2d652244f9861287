"""lfcs report without a browser: sections, escaping, hashes, the CSP, the bad-input contract."""

from __future__ import annotations

import hashlib
import html
import json
import re

import numpy as np
import pytest

from lfcs.report.assemble import assemble_report
from lfcs.report.inputs import read_audit_input
from lfcs.report.html import STYLE, content_security_policy, report_html
from lfcs.testing.contract import check_contract, room_map, run_inprocess

EVIL = '<script>alert("x")</script><img src=https://evil.example/p.png onerror=alert(1)>'


def _trajectory(path, n=40, lost=()):
    t = np.arange(n) * 0.5
    rows = ["t,x,y,theta,cov_xx,cov_xy,cov_xt,cov_yy,cov_yt,cov_tt,n_extracted,n_matched,nis,lost"]
    for k in range(n):
        rows.append(f"{t[k]},{0.1 * k},{2.0},{0.0},{1e-4 * (1 + k % 5)},0,0,{1e-4},0,1e-5,5,"
                    f"{3 + k % 3},1.5,{int(k in lost)}")
    path.write_text("\n".join(rows) + "\n")
    return path


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """A two-height audit of the simulator's room with hostile room and layer names, a
    trajectory and its evaluation, all written by the CLI."""
    d = tmp_path_factory.mktemp("report")
    m = room_map(d / "room.json")
    audit = d / "audit.json"
    res = run_inprocess("audit", m, "--compare-heights", "0.3", "2.0", "--resolution", "0.5",
                        "--json", audit, "-q")
    assert res.code == 0, res
    doc = json.loads(audit.read_text())
    doc["rooms"] = [{"name": EVIL, "cells": 10, "fraction": 0.5},
                    {"name": "Küche & Bad", "cells": 4, "fraction": 1.0}]
    doc["other_heights"][0]["rooms"] = [{"name": EVIL, "cells": 10, "fraction": 0.25}]
    doc["faces"]["layer"][0] = EVIL
    doc["warnings"] = [f"coverage below 0.8 {EVIL}"]
    doc["map"]["source"] = EVIL
    evil_audit = d / "audit <b>&amp;.json"
    evil_audit.write_text(json.dumps(doc))
    traj = _trajectory(d / "walk.csv", lost=(7, 8))
    evaluation = d / "eval.json"
    res = run_inprocess("evaluate", traj, "--truth", traj, "--json", evaluation)
    assert res.code == 0, res
    relations = d / "walk.relations"  # consecutive poses 0.5 s apart, 0.1 m along x
    relations.write_text("".join(f"{0.5 * k} {0.5 * (k + 1)} 0.1 0 0 0 0 0\n" for k in range(39)))
    eval_rel = d / "eval-relations.json"
    res = run_inprocess("evaluate", traj, "--relations", relations, "--json", eval_rel)
    assert res.code == 0, res
    return {"dir": d, "audit": audit, "evil": evil_audit, "traj": traj, "eval": evaluation,
            "eval_rel": eval_rel}


@pytest.fixture(scope="module")
def text(inputs):
    """The report of every input (through the CLI, the contract checked)."""
    out = inputs["dir"] / "out" / "r.html"
    out.parent.mkdir()
    check_contract(["report", "--audit", inputs["evil"], "--evaluation", inputs["eval"],
                    "--trajectory", inputs["traj"], "-o", out], [inputs["dir"]], [out], expect=0)
    return out.read_text("utf-8")


def test_audit_and_evaluate_record_their_command_line(inputs):
    from lfcs import __version__

    audit = json.loads(inputs["audit"].read_text())
    assert audit["command"] == ["lfcs", "audit", str(inputs["dir"] / "room.json"),
                                "--compare-heights", "0.3", "2.0", "--resolution", "0.5",
                                "--json", str(inputs["audit"]), "-q"]
    assert audit["version"] == 3 and audit["lfcs_version"] == __version__
    best = audit["comparison"]["best_height"]
    assert audit["summary"]["height"] == best  # the report is of the best height ...
    assert [o["height"] for o in audit["other_heights"]] == [{0.3: 2.0, 2.0: 0.3}[best]]
    ev = json.loads(inputs["eval"].read_text())
    assert ev["command"][:3] == ["lfcs", "evaluate", str(inputs["traj"])]
    # rows 7 and 8 are lost (an old CSV without status: lost -> "lost"): not scored
    assert len(ev["series"]["absolute"]["t"]) == ev["absolute"]["matched"] == 38
    assert ev["version"] == 3 and (ev["tracked"], ev["lost"]) == (38, 2)


def test_sections_figures_and_tables_are_present(text):
    for key in ("summary", "height-0_3", "height-2", "rooms", "runs", "provenance"):
        assert f'<section id="{key}">' in text, key
    for key in ("heatmap-0_3", "zones-0_3", "heatmap-2", "zones-2", "rooms", "error-1", "route-1",
                "track-1"):
        assert re.search(rf'<figure id="{key}"><img src="data:image/png;base64,', text), key
    assert text.count("<figure ") == 8
    assert text.count("Fig. 8.") == 1 and "Fig. 9." not in text
    assert "coloured by the filter&#x27;s own position std (cm)" in text or \
        "coloured by the filter's own position std (cm)" in text
    assert "Best scanning height:" in text
    assert "lfcs audit " in text and "lfcs evaluate " in text  # the recorded commands
    assert "lfcs report --audit" in text


def test_input_hashes_and_version_are_shown(inputs, text):
    from lfcs import __version__

    for key in ("evil", "eval", "traj"):
        digest = hashlib.sha256(inputs[key].read_bytes()).hexdigest()
        assert digest in text, key
    assert f"lfcs {__version__}" in text


def test_everything_from_the_inputs_is_escaped(text):
    assert "<script" not in text and "<b>" not in text and "onerror=alert(1)>" not in text
    assert html.escape(EVIL) in text                       # shown, as text, in each place
    assert text.count("evil.example") == text.count(html.escape(EVIL)) >= 5
    assert html.escape("Küche & Bad") in text
    assert html.escape("audit <b>&amp;.json") in text
    srcs = re.findall(r'\ssrc="([^"]*)"', text)
    assert srcs and all(s.startswith("data:image/png;base64,") for s in srcs)
    assert not re.search(r'\s(href|action|srcset|poster|data)="(?!#)', text)


def test_the_policy_allows_only_the_inline_style_and_data_images(text):
    csp = content_security_policy()
    assert f'<meta http-equiv="Content-Security-Policy" content="{html.escape(csp)}">' in text
    assert "default-src 'none'" in csp and "img-src data:" in csp and "script-src 'none'" in csp
    assert text.index("Content-Security-Policy") < text.index("<style>")
    assert f"<style>{STYLE}</style>" in text and "@media print" in STYLE
    assert "<script" not in text and "<link" not in text


def test_several_evaluations_are_compared_side_by_side(inputs, tmp_path):
    out = tmp_path / "r.html"
    check_contract(["report", "--audit", inputs["audit"], "--evaluation", inputs["eval"],
                    "--evaluation", inputs["eval_rel"], "-o", out], [inputs["dir"]], [out],
                   expect=0)
    text = out.read_text()
    assert re.findall(r'<figure id="([^"]+)"', text)[4:] == ["scores", "error-1", "error-2"]
    ev = json.loads(inputs["eval_rel"].read_text())
    # 3 of the 39 relations have an end on the lost rows 7, 8: not scored, counted apart
    assert ev["relations"]["used"] == len(ev["series"]["relations"]["t"]) == 36
    assert ev["relations"]["untracked"] == 3 and ev["relations_all_rows"]["used"] == 39
    assert f"{ev['relations']['trans_mean']:.3g} ± " in text


def test_a_single_height_audit_says_how_to_compare(tmp_path):
    m = room_map(tmp_path / "room.json")
    audit, out = tmp_path / "a.json", tmp_path / "r.html"
    assert run_inprocess("audit", m, "--resolution", "0.5", "--json", audit, "-q").code == 0
    check_contract(["report", "--audit", audit, "-o", out], [audit], [out], expect=0)
    text = out.read_text()
    assert "--compare-heights" in text and text.count("<figure ") == 2
    assert '<section id="runs">' not in text and '<section id="rooms">' not in text


def test_assembly_is_a_pure_function_of_the_models(inputs):
    audit, source = read_audit_input(inputs["audit"])
    a = assemble_report(audit, source, version="9.9", command=["lfcs", "report"])
    b = assemble_report(audit, source, version="9.9", command=["lfcs", "report"])
    assert a == b
    assert [s.key for s in a.sections] == ["summary", "height-0_3", "height-2", "provenance"]
    summary = a.sections[0].tables[0]
    assert [row[0] for row in summary.rows] == ["0.3 m", "2 m"]
    images = {f.key: b"\x89PNG" for f in a.figures}
    assert "lfcs 9.9" in report_html(a, images)


def test_the_size_limit_draws_smaller_then_refuses(inputs, tmp_path, monkeypatch):
    out = tmp_path / "r.html"
    args = ["report", "--audit", inputs["audit"], "-o", out]
    check_contract(args, [inputs["dir"]], [out], expect=0)
    size = out.stat().st_size
    monkeypatch.setenv("LFCS_MAX_REPORT_BYTES", str(int(size * 0.6)))
    check_contract(args, [inputs["dir"]], [out], expect=0)
    assert out.stat().st_size <= size * 0.6 and out.read_text().count("<figure ") == 4
    monkeypatch.setenv("LFCS_MAX_REPORT_BYTES", "20000")
    out = tmp_path / "tiny.html"
    res = check_contract(["report", "--audit", inputs["audit"], "-o", out], [inputs["dir"]], [out],
                         expect=2)
    assert str(out) in res.err and "LFCS_MAX_REPORT_BYTES" in res.err


def _broken(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("case, needle", [
    ("truncated audit", "invalid JSON"),
    ("audit version 1", "version 1"),
    ("not an audit", "not an lfcs-audit report"),
    ("per-cell lengths differ", "per_cell.class has"),
    ("far cells", "from the origin"),
    ("truncated evaluation", "invalid JSON"),
    ("evaluation series lengths differ", "series"),
    ("bad trajectory", "line 2: 3 values, the header has 4 columns"),
    ("missing trajectory", "no such file"),
])
def test_bad_inputs_are_one_line_naming_the_file(inputs, tmp_path, case, needle):
    audit_text = inputs["audit"].read_text()
    doc = json.loads(audit_text)
    args = {"audit": inputs["audit"], "eval": inputs["eval"], "traj": inputs["traj"]}
    if case == "truncated audit":
        args["audit"] = _broken(tmp_path, "a.json", audit_text[: len(audit_text) // 2])
    elif case == "audit version 1":
        args["audit"] = _broken(tmp_path, "a.json", json.dumps({**doc, "version": 1}))
    elif case == "not an audit":
        args["audit"] = _broken(tmp_path, "a.json", inputs["eval"].read_text())
    elif case == "per-cell lengths differ":
        doc["other_heights"][0]["per_cell"]["class"].pop()
        args["audit"] = _broken(tmp_path, "a.json", json.dumps(doc))
    elif case == "far cells":
        doc["per_cell"]["x"][0] = 1e9
        args["audit"] = _broken(tmp_path, "a.json", json.dumps(doc))
    elif case == "truncated evaluation":
        args["eval"] = _broken(tmp_path, "e.json", inputs["eval"].read_text()[:100])
    elif case == "evaluation series lengths differ":
        ev = json.loads(inputs["eval"].read_text())
        ev["series"]["absolute"]["t"].pop()
        args["eval"] = _broken(tmp_path, "e.json", json.dumps(ev))
    elif case == "bad trajectory":
        args["traj"] = _broken(tmp_path, "t.csv", "t,x,y,theta\n0,1,2\n")
    else:
        args["traj"] = tmp_path / "gone.csv"
    out = tmp_path / "r.html"
    res = check_contract(["report", "--audit", args["audit"], "--evaluation", args["eval"],
                          "--trajectory", args["traj"], "-o", out],
                         [inputs["dir"], tmp_path], [out], expect=2)
    bad = next(str(p) for p in args.values() if str(p).startswith(str(tmp_path)))
    assert needle in res.err and bad in res.err, res
    assert not out.exists()


@pytest.mark.parametrize("which", ["audit", "eval", "traj"])
def test_an_output_that_is_an_input_is_refused(inputs, which):
    victim = inputs[which]
    res = check_contract(["report", "--audit", inputs["audit"], "--evaluation", inputs["eval"],
                          "--trajectory", inputs["traj"], "-o", victim], [inputs["dir"]], [],
                         expect=2)
    assert "overwrite the input" in res.err and str(victim) in res.err


def test_unwritable_or_linked_outputs_are_refused(inputs, tmp_path):
    link = tmp_path / "link.html"
    link.symlink_to(inputs["audit"])
    for out, needle in ((tmp_path / "missing" / "r.html", "missing"), (link, "overwrite"),
                        (tmp_path, "directory")):
        res = check_contract(["report", "--audit", inputs["audit"], "-o", out],
                             [inputs["dir"], tmp_path], [], expect=2)
        assert needle in res.err, res


def test_an_audit_of_a_buildings_inside_says_the_outdoor_area_left_out(tmp_path):
    from lfcs.io.maps.mapjson import write_map
    from lfcs.linemap import LineMap

    # an L of inner faces (free inside): its notch, 25 m2 of the convex hull, is outdoors
    v = np.array([(0, 0), (10, 0), (10, 5), (5, 5), (5, 10), (0, 10)], float)
    e = np.roll(v, -1, axis=0)
    d = e - v
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    m = tmp_path / "l.json"
    write_map(LineMap.from_faces(v, e, n), m)
    audit, out = tmp_path / "a.json", tmp_path / "r.html"
    assert run_inprocess("audit", m, "--resolution", "0.5", "--json", audit, "-q").code == 0
    outdoor = json.loads(audit.read_text())["summary"]["outdoor_area_m2"]
    assert 5.0 < outdoor < 12.5, outdoor  # the hull's notch triangle, less the 0.25 m clearance
    check_contract(["report", "--audit", audit, "-o", out], [audit], [out], expect=0)
    assert f"(the building&#x27;s inside; {outdoor:.3g} m² outdoors left out)." in out.read_text()
