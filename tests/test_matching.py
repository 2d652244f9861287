import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.features import ObservedLines
from lfcs.geometry import lines_to_frame
from lfcs.linemap import LineMap
from lfcs.localization.matching.nearest import MahalanobisMatcher, MatcherParams, SegmentGrid
from lfcs.simulation.simple import room_map

R_OBS = np.diag([1e-4, 1e-5])


def to_frame(points, pose):
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    d = np.asarray(points, float) - (x, y)
    return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], -1)


def observe(linemap, idx, pose, start=None, end=None, cov=R_OBS):
    """Observed lines of map lines ``idx`` seen exactly from ``pose``."""
    rho_f, alpha_f = lines_to_frame(linemap.rho[idx], linemap.alpha[idx], pose)
    s = linemap.start[idx] if start is None else np.asarray(start, float)
    e = linemap.end[idx] if end is None else np.asarray(end, float)
    k = len(idx)
    return ObservedLines(rho_f, alpha_f, np.tile(cov, (k, 1, 1)), np.full(k, 20),
                         to_frame(s, pose), to_frame(e, pose))


def thin_wall():
    # a wall along y = 2 drawn as two faces: the lower one faces -y, the upper one +y
    return LineMap.from_faces([[0.0, 2.0], [5.0, 2.0]], [[5.0, 2.0], [0.0, 2.0]],
                              [[0.0, -1.0], [0.0, 1.0]])


def test_a_face_seen_from_behind_never_matches():
    wall = thin_wall()
    m = MahalanobisMatcher()
    pm = m.prepare(wall)
    below, above = (2.5, 0.0, 0.0), (2.5, 4.0, 0.0)
    P = np.eye(3) * 0.01
    obs = observe(wall, [0], below)
    assert m.match(pm, obs, below, P)[1].tolist() == [0]
    obs_up = observe(wall, [1], above)
    assert m.match(pm, obs_up, above, P)[1].tolist() == [1]
    # the lower face's line as seen from above would be behind it: no match at all
    only_lower = wall.select([0])
    assert m.match(m.prepare(only_lower), obs_up, above, P)[0].size == 0


def test_overlap_decides_between_collinear_segments():
    # two collinear wall pieces on x = 4 (same rho, alpha): only the overlap tells them apart
    wall = LineMap.from_faces([[4.0, -6.0], [4.0, 2.0]], [[4.0, -3.0], [4.0, 5.0]],
                              [[-1.0, 0.0], [-1.0, 0.0]])
    m = MahalanobisMatcher(MatcherParams(overlap_tolerance=0.2))
    pm = m.prepare(wall)
    pose, P = (0.0, 0.0, 0.0), np.eye(3) * 0.01
    seen = observe(wall, [1], pose, start=[[4.0, 3.0]], end=[[4.0, 4.0]])
    assert m.match(pm, seen, pose, P)[1].tolist() == [1]
    seen = observe(wall, [0], pose, start=[[4.0, -5.0]], end=[[4.0, -4.0]])
    assert m.match(pm, seen, pose, P)[1].tolist() == [0]
    # in the gap, 0.5 m from either piece: beyond the tolerance -> unmatched
    gap = observe(wall, [0], pose, start=[[4.0, -1.0]], end=[[4.0, 1.5]])
    assert m.match(pm, gap, pose, P)[0].size == 0
    within = observe(wall, [0], pose, start=[[4.0, -1.0]], end=[[4.0, 1.85]])
    assert m.match(pm, within, pose, P)[1].tolist() == [1]


def test_mahalanobis_not_euclidean_choice():
    # parallel walls at x = 2 (uncertain map line) and x = 2.35 (precise); observed at 2.2
    cov = np.array([np.diag([0.04, 1e-6]), np.diag([1e-6, 1e-6])])
    walls = LineMap.from_faces([[2.0, -3.0], [2.35, -3.0]], [[2.0, 3.0], [2.35, 3.0]],
                               [[-1.0, 0.0], [-1.0, 0.0]], covariance=cov)
    m = MahalanobisMatcher(MatcherParams(max_distance=1.0))
    obs = ObservedLines([2.2], [0.0], [R_OBS], [30], [[2.2, -1.0]], [[2.2, 1.0]])
    P = np.diag([1e-4, 1e-4, 1e-6])
    assert m.match(m.prepare(walls), obs, (0, 0, 0), P)[1].tolist() == [0]
    assert m.match_numpy(m.prepare(walls), obs, (0, 0, 0), P)[1].tolist() == [0]
    # the pose uncertainty counts too: with a tight map line 0 is rejected by the gate
    tight = LineMap.from_faces(walls.start[:1], walls.end[:1], walls.normal[:1])
    assert m.match(m.prepare(tight), obs, (0, 0, 0), P)[0].size == 0
    wide = np.diag([0.05, 0.05, 1e-6])
    assert m.match(m.prepare(tight), obs, (0, 0, 0), wide)[1].tolist() == [0]


def test_room_lines_match_themselves_from_an_offset_pose():
    room = room_map()
    truth = np.array([3.0, 2.5, 0.4])
    facing = np.flatnonzero(lines_to_frame(room.rho, room.alpha, truth)[0] > 0)
    obs = observe(room, facing, truth)
    m = MahalanobisMatcher()
    guess = truth + [0.15, -0.1, 0.03]
    oi, mi = m.match(m.prepare(room), obs, guess, np.diag([0.04, 0.04, 0.01]))
    assert oi.tolist() == list(range(len(facing))) and mi.tolist() == facing.tolist()


def random_map(rng, n):
    start = rng.uniform(-20, 20, (n, 2))
    ang = rng.uniform(-math.pi, math.pi, n)
    length = rng.uniform(0.3, 6.0, n)
    end = start + length[:, None] * np.stack([np.cos(ang), np.sin(ang)], -1)
    sign = rng.choice([-1.0, 1.0], n)
    normal = sign[:, None] * np.stack([-np.sin(ang), np.cos(ang)], -1)
    cov = np.tile(np.diag([1e-4, 1e-5]), (n, 1, 1)) * rng.uniform(0, 3, (n, 1, 1))
    return LineMap.from_faces(start, end, normal, covariance=cov)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 100_000), st.integers(5, 300), st.floats(0.3, 4.0))
def test_grid_index_equals_brute_force(seed, n, cell):
    rng = np.random.default_rng(seed)
    lm = random_map(rng, n)
    pose = np.array([*rng.uniform(-15, 15, 2), rng.uniform(-math.pi, math.pi)])
    idx = rng.choice(n, size=min(n, 12), replace=False)
    obs = observe(lm, idx, pose)
    noisy = ObservedLines(np.abs(obs.rho + rng.normal(0, 0.05, len(idx))),
                          obs.alpha + rng.normal(0, 0.02, len(idx)), obs.covariance,
                          obs.n_points, obs.start + rng.normal(0, 0.3, (len(idx), 2)),
                          obs.end + rng.normal(0, 0.3, (len(idx), 2)))
    P = np.diag(rng.uniform(1e-4, 0.2, 3))
    grid = MahalanobisMatcher(MatcherParams(cell_size=cell))
    brute = MahalanobisMatcher(MatcherParams(index="brute"))
    got = grid.match(grid.prepare(lm), noisy, pose, P)
    ref = brute.match(brute.prepare(lm), noisy, pose, P)
    np_ref = brute.match_numpy(brute.prepare(lm), noisy, pose, P)
    for a, b in zip(got, ref):
        assert a.tolist() == b.tolist()
    for a, b in zip(np_ref, ref):
        assert a.tolist() == b.tolist()


def test_grid_query_is_local_on_a_large_map():
    rng = np.random.default_rng(1)
    local = random_map(rng, 100)
    far = [LineMap.from_faces(local.start + (dx, dy), local.end + (dx, dy), local.normal)
           for dx in range(100, 1100, 100) for dy in range(0, 1000, 100)][:99]
    big = LineMap.concatenate([local, *far])
    assert len(big) == 10_000
    m = MahalanobisMatcher()
    pose = (0.0, 0.0, 0.0)
    obs = observe(local, np.arange(10), pose)
    big_c = m.candidates(m.prepare(big), obs, pose)
    assert big_c.max() < 100               # none of the far-away copies is looked at
    P = np.eye(3) * 0.01
    small = m.match(m.prepare(local), obs, pose, P)
    large = m.match(m.prepare(big), obs, pose, P)
    assert small[1].tolist() == large[1].tolist() and len(small[1]) > 0


def test_segment_grid_lists_every_segment_in_its_cells():
    g = SegmentGrid.build(np.array([[0.0, 0.0], [5.0, 5.0]]), np.array([[3.0, 0.5], [9.0, 9.0]]),
                          cell=1.0)
    assert g.query_box((1.2, 0.1), (1.4, 0.2)).tolist() == [0]
    assert g.query_box((8.5, 8.5), (8.6, 8.6)).tolist() == [1]
    assert g.query_box((20, 20), (30, 30)).size == 0


def test_empty_inputs():
    m = MahalanobisMatcher()
    pm = m.prepare(room_map())
    oi, mi = m.match(pm, ObservedLines.empty(), (1, 1, 0), np.eye(3))
    assert oi.size == mi.size == 0
    oi, mi = m.match(m.prepare(LineMap.empty()), observe(room_map(), [0], (2, 2, 0)), (2, 2, 0),
                     np.eye(3))
    assert oi.size == 0
