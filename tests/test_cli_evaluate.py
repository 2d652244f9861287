"""``lfcs evaluate`` through the CLI: JSON report, truth errors, bad input."""

import json

import numpy as np
import pytest

from conftest import assert_user_error, run_cli
from lfcs.io.results.evaluation_json import EvaluationReport
from lfcs.localization.se2 import between
from lfcs.localization.pipeline import Estimate
from lfcs.io.trajectories.trajectory import write_trajectory


def _traj(path, t, poses, lost=None):
    lost = np.zeros(len(t), bool) if lost is None else lost
    write_trajectory(path, [Estimate(float(a), *map(float, p), np.eye(3) * 0.01, 3, 2, 1.0,
                                       bool(l)) for a, p, l in zip(t, poses, lost)])


@pytest.fixture
def files(tmp_path):
    t = np.arange(20) * 0.5
    truth = np.column_stack([np.cos(t), np.sin(t), t + np.pi / 2])
    est = truth.copy()
    est[10:, 0] += 0.2                               # a 20 cm jump after scan 10
    lost = np.zeros(20, bool)
    lost[15:] = True
    _traj(tmp_path / "est.csv", t, est, lost)
    _traj(tmp_path / "truth.csv", t, truth)
    rel = between(truth[:-1], truth[1:])
    lines = [f"{float(a)!r} {float(b)!r} {float(r[0])!r} {float(r[1])!r} 0 0 0 {float(r[2])!r}"
             for a, b, r in zip(t[:-1], t[1:], rel)]
    lines.append("100.0 101.0 0 0 0 0 0 0")           # not in the trajectory
    (tmp_path / "r.relations").write_text("\n".join(lines) + "\n")
    return tmp_path


def test_relations_and_truth_report(files):
    out = files / "score.json"
    res = run_cli("evaluate", files / "est.csv", "--relations", files / "r.relations",
                  "--truth", files / "truth.csv", "--json", out, "--png", files / "e.png")
    assert res.code == 0, res
    doc = EvaluationReport.model_validate(json.loads(out.read_text()))
    r = doc.relations
    # rows 15-19 are lost: the 5 relations with an end there are not scored
    assert (r.used, r.missing, r.untracked) == (14, 1, 5) and doc.rows == "tracked"
    # only the relation across the jump is off: its error is 0.2 m rotated into a frame
    assert r.trans_max == pytest.approx(0.2, abs=1e-9)
    assert r.trans_mean == pytest.approx(0.2 / 14, abs=1e-9)
    every = doc.relations_all_rows                    # version 2's figure, kept
    assert (every.used, every.untracked) == (19, 0)
    assert every.trans_mean == pytest.approx(0.2 / 19, abs=1e-9)
    assert doc.lost == 5 and doc.lost_fraction == pytest.approx(0.25)
    assert (doc.tracked, doc.unconfirmed) == (15, 0)
    assert doc.absolute.matched == 15 and 0.05 < doc.absolute.trans_rmse < 0.2
    assert (files / "e.png").stat().st_size > 1000
    assert "relations (tracked rows): 14 used, 1 missing, 5 with an end not tracked" in res.out
    assert "lost: t 7.500 .. 9.500 s (5 rows)" in res.out


@pytest.mark.parametrize("case", ["no-reference", "same-output", "nan", "bad-tolerance"])
def test_bad_input_is_one_line(files, case):
    est, rel = files / "est.csv", files / "r.relations"
    if case == "no-reference":
        res = run_cli("evaluate", est)
        assert_user_error(res, "--relations")
    elif case == "same-output":
        res = run_cli("evaluate", est, "--relations", rel, "--json", rel)
        assert_user_error(res, "choose another output path")
        assert rel.read_text().startswith("0.0 0.5")
    elif case == "nan":
        text = est.read_text().splitlines()
        parts = text[3].split(",")
        parts[1] = "nan"
        text[3] = ",".join(parts)
        est.write_text("\n".join(text) + "\n")
        res = run_cli("evaluate", est, "--relations", rel, "--json", files / "o.json")
        assert_user_error(res, "line 4: x 'nan' is not a finite number")
        assert not (files / "o.json").exists()
    else:
        res = run_cli("evaluate", est, "--relations", rel, "--tolerance", "nan")
        assert_user_error(res, "--tolerance")


def _status_traj(path, t, poses, statuses):
    write_trajectory(path, [Estimate(float(a), *map(float, p), np.eye(3) * 0.01, 3, 2, 1.0,
                                     s != "tracking", 2, confirmed=s != "unconfirmed")
                            for a, p, s in zip(t, poses, statuses)])


def _relations(path, t, truth, pairs):
    rel = between(truth[[a for a, _ in pairs]], truth[[b for _, b in pairs]])
    path.write_text("".join(" ".join(repr(float(v)) for v in (t[a], t[b], r[0], r[1], 0, 0, 0,
                                                              r[2])) + "\n"
                            for (a, b), r in zip(pairs, rel)))


@pytest.fixture
def global_start(tmp_path):
    """Rows 0-4 unconfirmed at a pose 500 m off (the odometry's guess of --global), rows
    12-13 lost 3 m off, every other row exact; relations between consecutive rows."""
    t = np.arange(20) * 0.5
    truth = np.column_stack([0.3 * np.arange(20), np.zeros(20), np.zeros(20)])
    est = truth.copy()
    est[:5, 0] += 500.0
    est[12:14, 1] += 3.0
    statuses = ["unconfirmed"] * 5 + ["tracking"] * 7 + ["lost"] * 2 + ["tracking"] * 6
    _status_traj(tmp_path / "g.csv", t, est, statuses)
    _relations(tmp_path / "g.relations", t, truth, [(k, k + 1) for k in range(19)])
    return tmp_path


def test_rows_before_confirmation_and_lost_rows_are_reported_not_scored(global_start):
    d = global_start
    res = run_cli("evaluate", d / "g.csv", "--relations", d / "g.relations", "--json",
                  d / "e.json")
    assert res.code == 0, res
    doc = EvaluationReport.model_validate(json.loads((d / "e.json").read_text()))
    assert (doc.version, doc.scans, doc.tracked, doc.unconfirmed, doc.lost) == (3, 20, 13, 5, 2)
    assert doc.untracked_fraction == pytest.approx(7 / 20)
    assert [(s.status, s.t_start, s.t_end, s.rows) for s in doc.untracked_spans] == [
        ("unconfirmed", 0.0, 2.0, 5), ("lost", 6.0, 6.5, 2)]
    r = doc.relations
    # 0-1 .. 4-5 touch the unconfirmed rows, 11-12, 12-13, 13-14 the lost ones
    assert (r.used, r.untracked, r.missing) == (11, 8, 0)
    assert r.trans_max == pytest.approx(0.0, abs=1e-9)       # the tracked rows are exact
    every = doc.relations_all_rows
    assert every.used == 19 and every.trans_max == pytest.approx(500.0, abs=1e-6)
    assert "13 tracked, 5 unconfirmed" in res.out and "unconfirmed: t 0.000 .. 2.000 s" in res.out
    assert "relations (every row, lost and unconfirmed too): 19 used" in res.out


def test_rows_all_scores_every_row_as_before(global_start):
    d = global_start
    res = run_cli("evaluate", d / "g.csv", "--relations", d / "g.relations", "--rows", "all",
                  "--truth", d / "g.csv", "--json", d / "a.json")
    assert res.code == 0, res
    doc = EvaluationReport.model_validate(json.loads((d / "a.json").read_text()))
    assert doc.rows == "all" and doc.relations == doc.relations_all_rows
    assert (doc.relations.used, doc.relations.untracked) == (19, 0)
    assert doc.absolute.matched == 20 and "relations (every row): 19 used" in res.out


def test_start_scores_only_the_relations_after_the_cut(global_start):
    """The split-map protocol: relations whose both scans lie after the map's last scan."""
    d = global_start
    res = run_cli("evaluate", d / "g.csv", "--relations", d / "g.relations", "--start", "7.0",
                  "--json", d / "s.json")
    assert res.code == 0, res
    r = EvaluationReport.model_validate(json.loads((d / "s.json").read_text())).relations
    # relations (14,15) .. (18,19) start at t = 7.0 s: 5 inside, 14 outside
    assert (r.used, r.untracked, r.outside, r.missing) == (5, 0, 14, 0)
    assert "14 outside --start/--end" in res.out
    res = run_cli("evaluate", d / "g.csv", "--relations", d / "g.relations", "--start", "6.0",
                  "--end", "7.0", "--json", d / "w.json")
    r = EvaluationReport.model_validate(json.loads((d / "w.json").read_text())).relations
    assert (r.used, r.untracked, r.outside) == (0, 2, 17) and r.trans_mean is None
    assert "none scored" in res.out
    res = run_cli("evaluate", d / "g.csv", "--relations", d / "g.relations", "--start", "8",
                  "--end", "7", "--json", d / "x.json")
    assert_user_error(res, "--start 8 is after --end 7")
    assert not (d / "x.json").exists()
