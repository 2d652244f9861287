"""Trajectory scores: relation metric and truth errors, known answers; relations reader."""

import math

import numpy as np
import pytest

from lfcs.errors import InputError
from lfcs.io.trajectories.relations import read_relations
from lfcs.localization.evaluation import (absolute_errors, relation_errors, relative_errors,
                                          rigid_alignment, summarize)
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
