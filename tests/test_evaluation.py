"""Trajectory scores: relation metric (tracked rows, windows) and truth errors, known answers;
relations reader."""

import math

import numpy as np
import pytest

from lfcs.errors import InputError
from lfcs.io.trajectories.relations import read_relations
from lfcs.localization.evaluation import (absolute_errors, relation_errors, relations_within,
                                          relative_errors, rigid_alignment, status_spans,
                                          summarize)
from lfcs.localization.se2 import between, compose


def test_relation_errors_known_answer():
    t = np.array([0.0, 1.0, 2.0])
    poses = np.array([[0, 0, 0], [1, 0, 0], [1, 1, math.pi / 2]], float)
    rel = between(poses[[0, 1]], poses[[1, 2]])      # exact relations ...
    rel[1, 0] += 0.1                                  # ... but one is 10 cm off in x
    rel[1, 2] += 0.02
    e = relation_errors(t, poses, [0.0, 1.0, 5.0], [1.0, 2.0, 6.0],
                        np.vstack([rel, [[0, 0, 0]]]))
    np.testing.assert_array_equal(e.used, [True, True, False])
    assert e.trans[0] == pytest.approx(0.0, abs=1e-12)
    assert e.trans[1] == pytest.approx(0.1, abs=1e-9)
    assert e.rot[1] == pytest.approx(0.02, abs=1e-12)
    assert math.isnan(e.trans[2])
    assert summarize(e.trans)["mean"] == pytest.approx(0.05)


def test_absolute_error_after_alignment_ignores_a_rigid_offset():
    rng = np.random.default_rng(1)
    truth = np.column_stack([rng.uniform(-5, 5, (50, 2)), rng.uniform(-3, 3, 50)])
    T = np.array([2.0, -1.0, 0.4])
    est = compose(np.broadcast_to(T, truth.shape), truth)
    trans, rot, A = absolute_errors(est, truth)
    assert trans.max() < 1e-9 and rot.max() < 1e-9
    np.testing.assert_allclose(compose(A, T), 0, atol=1e-9)
    rt, rr = relative_errors(est, truth)
    assert rt.max() < 1e-9 and rr.max() < 1e-9


def test_rigid_alignment_least_squares_with_noise():
    xy = np.array([[0, 0], [4, 0], [4, 3], [0, 3]], float)
    noisy = xy + np.array([[0.1, 0], [-0.1, 0], [0.1, 0], [-0.1, 0]])
    np.testing.assert_allclose(rigid_alignment(noisy, xy), 0, atol=0.02)


def test_relations_reader(tmp_path):
    p = tmp_path / "r.relations"
    p.write_text("# comment\n1.5 2.5 0.1 0.2 0 0 0 0.3\n\n3 4 -1 0 0 0 0 -0.1\n")
    rel = read_relations(p)
    np.testing.assert_array_equal(rel.t1, [1.5, 3])
    np.testing.assert_array_equal(rel.pose, [[0.1, 0.2, 0.3], [-1, 0, -0.1]])
    p.write_text("1 2 0 0 0 0 0\n")
    with pytest.raises(InputError, match="line 1: expected 8 fields"):
        read_relations(p)
    p.write_text("1 2 0 nan 0 0 0 0\n")
    with pytest.raises(InputError, match="line 1: y 'nan' is not finite"):
        read_relations(p)
    p.write_text("")
    with pytest.raises(InputError, match="no relations"):
        read_relations(p)


def test_relations_sharing_a_stamp_all_count():
    t = np.array([0.0, 1.0, 2.0])
    poses = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], float)
    e = relation_errors(t, poses, [0.0, 0.0], [1.0, 2.0], [[1, 0, 0], [2, 0, 0]])
    assert e.used.all() and np.allclose(e.trans, 0)


def test_relations_with_an_untracked_end_are_counted_apart_not_scored():
    # rows 0-1 unconfirmed (a pose 500 m off, as --global's guess), row 3 lost
    t = np.arange(6.0)
    poses = np.array([[500, 0, 0], [501, 0, 0], [2, 0, 0], [3, 0.3, 0], [4, 0, 0],
                      [5, 0, 0]], float)
    tracked = np.array([False, False, True, False, True, True])
    truth = np.column_stack([t, np.zeros(6), np.zeros(6)])
    t1, t2 = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 2.0, 9.0]), np.array([1, 2, 3, 4, 5, 4, 10.0])
    rel = between(truth[[0, 1, 2, 3, 4, 2, 0]], truth[[1, 2, 3, 4, 5, 4, 1]])
    e = relation_errors(t, poses, t1, t2, rel, tracked=tracked)
    np.testing.assert_array_equal(e.used, [False, False, False, False, True, True, False])
    np.testing.assert_array_equal(e.untracked, [True, True, True, True, False, False, False])
    np.testing.assert_allclose(e.trans[e.used], 0, atol=1e-12)   # rows 2, 4, 5 are exact
    every = relation_errors(t, poses, t1, t2, rel)                # the old all-rows figure
    np.testing.assert_array_equal(every.used, [True] * 6 + [False])
    assert not every.untracked.any()
    assert every.trans[1] == pytest.approx(500.0) and every.trans[2] == pytest.approx(0.3)
    none = relation_errors(t[:0], poses[:0], t1, t2, rel, tracked=tracked[:0])  # no rows at all
    assert not none.used.any() and not none.untracked.any()


def test_relations_within_a_window_need_both_stamps_inside():
    t1 = np.array([0.0, 5.0, 10.0, 12.0, 20.0])
    t2 = np.array([6.0, 11.0, 4.0, 15.0, 21.0])
    np.testing.assert_array_equal(relations_within(t1, t2, 5.0), [False, True, False, True, True])
    np.testing.assert_array_equal(relations_within(t1, t2, 5.0, 15.0),
                                  [False, True, False, True, False])
    assert relations_within(t1, t2).all()


def test_status_spans_are_the_runs_of_equal_status():
    t = np.arange(7) * 0.5
    status = np.array(["unconfirmed", "unconfirmed", "tracking", "lost", "tracking",
                       "tracking", "lost"])
    assert status_spans(t, status) == [("unconfirmed", 0.0, 0.5, 2), ("tracking", 1.0, 1.0, 1),
                                       ("lost", 1.5, 1.5, 1), ("tracking", 2.0, 2.5, 2),
                                       ("lost", 3.0, 3.0, 1)]
    assert status_spans(t[:0], status[:0]) == []
