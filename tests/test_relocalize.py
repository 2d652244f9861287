import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.features import ObservedLines
from lfcs.geometry import lines_to_frame, wrap_angle
from lfcs.simulation import simple as sm
from lfcs.localization.recovery.relocalize import (
    MapScorer,
    RelocalizeParams,
    distinct_best,
    pair_hypotheses,
    relocalize,
)
from lfcs.plugins.manager import load_registries

ROOM = sm.room_map()          # 10 x 8 m with a pillar at (6.5, 5)
EXTRACTOR = load_registries().extractors.create("split-and-merge")


def to_frame(points, pose):
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    d = np.asarray(points, float) - (x, y)
    return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], -1)


def observe(idx, pose):
    rho_f, alpha_f = lines_to_frame(ROOM.rho[idx], ROOM.alpha[idx], pose)
    k = len(idx)
    return ObservedLines(rho_f, alpha_f, np.tile(np.diag([1e-4, 1e-5]), (k, 1, 1)),
                         np.full(k, 20), to_frame(ROOM.start[idx], pose),
                         to_frame(ROOM.end[idx], pose))


def pose_error(poses, truth):
    return np.hypot(*(poses[:, :2] - truth[:2]).T), np.abs(wrap_angle(poses[:, 2] - truth[2]))


def test_two_exact_walls_give_the_exact_pose():
    truth = np.array([3.0, 2.5, 0.7])
    hyps = pair_hypotheses(observe([0, 1], truth), ROOM)       # two perpendicular outer walls
    d, a = pose_error(hyps, truth)
    assert d.min() < 1e-9 and a[np.argmin(d)] < 1e-12
    # the two walls of a rectangle fix the pose up to which corner: a handful of hypotheses
    assert 1 <= len(hyps) <= 8


def test_parallel_lines_give_no_hypothesis():
    truth = np.array([3.0, 2.5, 0.0])
    assert len(pair_hypotheses(observe([0, 2], truth), ROOM)) == 0    # floor and ceiling walls


def test_scorer_counts_points_on_faces():
    scorer = MapScorer.build(ROOM, 0.05, 0.1)
    pts = np.array([[1.0, 0.0], [1.0, 0.08], [1.0, 0.5], [50.0, 50.0]])   # sensor frame
    s = scorer.score(pts, [[0.0, 0.0, math.pi / 2], [9.0, 4.0, 0.0]])
    # pose 1: points at (0, 1), (-0.08, 1), (-0.5, 1), far: on x = 0 for the first two -> 2/4
    # pose 2: (10, 4), (10, 4.08), (10, 4.5) on x = 10 -> 3/4
    assert s.tolist() == [0.5, 0.75]


def test_distinct_best_suppresses_near_duplicates():
    poses = np.array([[0.0, 0, 0], [0.1, 0, 0], [3.0, 0, 0], [0.0, 0, 1.0]])
    kept, scores = distinct_best(poses, np.array([0.9, 0.95, 0.5, 0.4]), 10, 0.5, 0.2)
    assert kept[:, 0].tolist() == [0.1, 3.0, 0.0] and scores.tolist() == [0.95, 0.5, 0.4]


@settings(max_examples=25, deadline=None)
@given(st.floats(1.0, 9.0), st.floats(1.0, 7.0), st.floats(-math.pi, math.pi))
def test_the_true_pose_is_among_the_hypotheses_of_a_real_scan(x, y, th):
    truth = np.array([x, y, th])
    if math.hypot(x - 6.5, y - 5.0) < 0.8:            # inside the pillar
        return
    scan = sm.raycast(ROOM, truth, noise=None)
    lines = EXTRACTOR.extract(scan)
    p = RelocalizeParams(min_line_length=0.5)
    poses, scores = relocalize(lines, scan.points(), ROOM, MapScorer.build(ROOM), p)
    long_pairs = [(a, b) for a in range(len(lines)) for b in range(a)
                  if min(lines.lengths[a], lines.lengths[b]) >= 0.5
                  and abs(math.sin(lines.alpha[a] - lines.alpha[b])) >= 0.5]
    if not long_pairs:
        assert len(poses) == 0
        return
    d, a = pose_error(poses, truth)
    near = (d < 0.1) & (a < math.radians(2))
    assert near.any()
    # and it scores (nearly) as well as the best: every point of an exact scan lies on a face
    assert scores[near].max() >= scores.max() - 0.02 and scores[near].max() > 0.95


def test_neighbour_pairs_dense_and_grid_agree_and_skip_far_copies():
    from lfcs.linemap import LineMap
    from lfcs.localization.recovery.relocalize import neighbour_pairs

    far = LineMap.concatenate([ROOM] + [LineMap.from_faces(ROOM.start + (100.0 * k, 0.0),
                                                           ROOM.end + (100.0 * k, 0.0),
                                                           ROOM.normal) for k in range(1, 300)])
    assert len(far) > 2048                              # the grid path
    i, j = neighbour_pairs(far, 11.0)
    n = len(ROOM)
    assert np.all(i // n == j // n)                      # never across copies 100 m apart
    di, dj = neighbour_pairs(ROOM, 11.0)                 # the dense path, one copy
    assert sorted(zip(di, dj)) == sorted((a, b) for a, b in zip(i, j) if a < n)
    assert len(di) == n * (n - 1)                        # a 10 x 8 room: all within 11 m
    assert len(neighbour_pairs(ROOM, 1.0)[0]) < n * (n - 1)
