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
    assert (r.used, r.missing) == (19, 1)
    # only the relation across the jump is off: its error is 0.2 m rotated into a frame
    assert r.trans_max == pytest.approx(0.2, abs=1e-9)
    assert r.trans_mean == pytest.approx(0.2 / 19, abs=1e-9)
    assert doc.lost == 5 and doc.lost_fraction == pytest.approx(0.25)
    assert doc.absolute.matched == 20 and 0.05 < doc.absolute.trans_rmse < 0.2
    assert (files / "e.png").stat().st_size > 1000
    assert "relations: 19 used, 1 missing" in res.out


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
