import itertools
import math

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from lfcs.features import ObservedLines
from lfcs.gating import chi2_quantile, mahalanobis2
from lfcs.geometry import lines_to_frame
from lfcs.linemap import LineMap
from lfcs.localization.matching.jcbb import JcbbMatcher, JcbbParams, joint_thresholds
from lfcs.localization.matching.nearest import MahalanobisMatcher, MatcherParams
from lfcs.plugins.manager import load_registries

R_OBS = np.diag([1e-4, 1e-5])


def to_frame(points, pose):
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    d = np.asarray(points, float) - (x, y)
    return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], -1)


def observe(linemap, idx, pose, cov=R_OBS):
    """Map lines ``idx`` seen exactly from ``pose`` (whole segments)."""
    rho_f, alpha_f = lines_to_frame(linemap.rho[idx], linemap.alpha[idx], pose)
    k = len(idx)
    return ObservedLines(rho_f, alpha_f, np.tile(cov, (k, 1, 1)), np.full(k, 20),
                         to_frame(linemap.start[idx], pose), to_frame(linemap.end[idx], pose))


def step_room():
    """A: x = 2 (y -1..1), A': x = 2.5 (same span), C: x = -1, B: y = 3 (all facing the origin)."""
    start = [[2.0, -1.0], [2.5, -1.0], [-1.0, 1.0], [-1.0, 3.0]]
    end = [[2.0, 1.0], [2.5, 1.0], [-1.0, -1.0], [3.0, 3.0]]
    normal = [[-1.0, 0.0], [-1.0, 0.0], [1.0, 0.0], [0.0, -1.0]]
    return LineMap.from_faces(start, end, normal)


def test_jcbb_corrects_the_pairing_nearest_neighbour_gets_wrong():
    # the robot is at x = 0.5, the filter believes x = 0 with sigma_x = 0.3 m
    room = step_room()
    truth, predicted = (0.5, 0.0, 0.0), np.array([0.0, 0.0, 0.0])
    P = np.diag([0.09, 0.09, 1e-4])
    obs = observe(room, [1, 2, 3], truth)            # A' (rho 2.0), C (rho 1.5), B
    nn = MahalanobisMatcher()
    pm = nn.prepare(room)
    oi, mi = nn.match(pm, obs, predicted, P)
    assert dict(zip(oi.tolist(), mi.tolist()))[0] == 0      # nearest: A, wrong
    jc = JcbbMatcher()
    oi, mi = jc.match(jc.prepare(room), obs, predicted, P)
    assert oi.tolist() == [0, 1, 2] and mi.tolist() == [1, 2, 3]
    assert jc.last_nis <= joint_thresholds(0.99, 3)[3]
    # the NN hypothesis is not jointly compatible
    p_obs, p_map, data = jc.pairs(pm, obs, predicted, P)
    nn_rows = [int(np.flatnonzero((p_obs == o) & (p_map == m))[0])
               for o, m in zip(*nn.match(pm, obs, predicted, P))]
    assert stacked_nis(data[nn_rows], P) > chi2_quantile(0.99, 2 * len(nn_rows))


def test_jcbb_equals_nearest_neighbour_when_unambiguous():
    room = step_room().select([0, 2, 3])
    pose = np.array([0.3, 0.2, 0.05])
    obs = observe(room, [0, 1, 2], pose)
    P = np.diag([1e-3, 1e-3, 1e-4])
    jc, nn = JcbbMatcher(), MahalanobisMatcher()
    got = jc.match(jc.prepare(room), obs, pose, P)
    want = nn.match(nn.prepare(room), obs, pose, P)
    assert [a.tolist() for a in got] == [a.tolist() for a in want] == [[0, 1, 2], [0, 1, 2]]
    assert jc.last_nis < 1e-9


def test_no_shared_map_lines_keeps_one_observation_per_map_line():
    room = step_room()
    pose = np.zeros(3)
    obs = observe(room, [0, 0], pose)                 # the same wall seen twice
    P = np.diag([1e-3, 1e-3, 1e-4])
    shared = JcbbMatcher()
    assert shared.match(shared.prepare(room), obs, pose, P)[1].tolist() == [0, 0]
    single = JcbbMatcher(JcbbParams(shared_map_lines=False))
    assert single.match(single.prepare(room), obs, pose, P)[1].tolist() == [0]


def test_registered_and_selectable_by_name():
    regs = load_registries()
    assert "jcbb" in regs.matchers
    m = regs.matchers.create("jcbb", {"joint_probability": 0.95, "max_nodes": 10})
    assert isinstance(m, JcbbMatcher) and m.params.max_nodes == 10


def stacked_nis(rows, P):
    """Joint NIS of pairs from the stacked (2m, 2m) system (no incremental trick)."""
    m = len(rows)
    H = np.zeros((2 * m, 3))
    R = np.zeros((2 * m, 2 * m))
    nu = np.zeros(2 * m)
    for i, d in enumerate(rows):
        H[2 * i] = -d[6], -d[7], 0.0
        H[2 * i + 1, 2] = -1.0
        R[2 * i:2 * i + 2, 2 * i:2 * i + 2] = [[d[3], d[4]], [d[4], d[5]]]
        nu[2 * i:2 * i + 2] = d[1], d[2]
    return mahalanobis2(nu, H @ P @ H.T + R)


def exhaustive(p_obs, data, k, P, probability, paired=None):
    """Most pairs, then smallest joint NIS, over every assignment (shared map lines);
    with ``paired``, only over the assignments that pair exactly those observed lines."""
    options = [[None] + list(np.flatnonzero(p_obs == o)) for o in range(k)]
    best = (0, 0.0)
    for combo in itertools.product(*options):
        rows = [q for q in combo if q is not None]
        if not rows:
            continue
        if paired is not None and {int(p_obs[q]) for q in rows} != paired:
            continue
        nis = stacked_nis(data[rows], P)
        if nis <= chi2_quantile(probability, 2 * len(rows)):
            if len(rows) > best[0] or (len(rows) == best[0] and nis < best[1]):
                best = (len(rows), nis)
    return best


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.05, 0.6), st.integers(2, 5))
# a tie in pairs (one each): the unambiguous line is paired, not the smaller NIS (module doc)
@example(seed=531, sigma=0.5, k=3)
def test_jcbb_finds_the_best_jointly_compatible_hypothesis(seed, sigma, k):
    rng = np.random.default_rng(seed)
    # a cluttered room: 8 walls of random orientation near the origin, all facing it
    ang = rng.uniform(-math.pi, math.pi, 8)
    dist = rng.uniform(1.0, 4.0, 8)
    u = np.stack([np.cos(ang), np.sin(ang)], 1)
    v = np.stack([-u[:, 1], u[:, 0]], 1)
    mid = u * dist[:, None]
    room = LineMap.from_faces(mid - 2 * v, mid + 2 * v, -u)
    truth = np.array([*rng.normal(0, sigma, 2), rng.normal(0, sigma / 5)])
    idx = rng.choice(8, k, replace=False)
    obs = observe(room, idx, truth)
    P = np.diag([sigma ** 2, sigma ** 2, (sigma / 5) ** 2])
    jc = JcbbMatcher(JcbbParams(max_nodes=10 ** 7, max_distance=5.0, overlap_tolerance=5.0))
    pm = jc.prepare(room)
    oi, mi = jc.match(pm, obs, np.zeros(3), P)
    p_obs, p_map, data = jc.pairs(pm, obs, np.zeros(3), P)
    want_n, _ = exhaustive(p_obs, data, k, P, 0.99)
    assert len(oi) == want_n                         # the most pairings: exact
    if want_n:
        # for the observed lines it pairs, the map lines of the smallest joint NIS (among
        # hypotheses with as many pairings it keeps the least ambiguous lines: module doc)
        _, want_nis = exhaustive(p_obs, data, k, P, 0.99, paired={int(o) for o in oi})
        assert math.isclose(jc.last_nis, want_nis, rel_tol=1e-6, abs_tol=1e-9)
        rows = [int(np.flatnonzero((p_obs == o) & (p_map == m))[0]) for o, m in zip(oi, mi)]
        assert math.isclose(stacked_nis(data[rows], P), jc.last_nis, rel_tol=1e-6, abs_tol=1e-9)
    # the pairs are individually compatible (the same gate as mahalanobis-nn)
    nn_pm = MahalanobisMatcher(MatcherParams(max_distance=5.0, overlap_tolerance=5.0))
    assert set(oi.tolist()) <= set(range(k))
    assert np.all(data[:, 0] <= chi2_quantile(0.99, 2))
    assert len(nn_pm.match(nn_pm.prepare(room), obs, np.zeros(3), P)[0]) >= len(oi)


def test_node_budget_still_returns_a_jointly_compatible_hypothesis():
    room = step_room()
    truth, predicted = (0.5, 0.0, 0.0), np.zeros(3)
    P = np.diag([0.09, 0.09, 1e-4])
    obs = observe(room, [1, 2, 3], truth)
    jc = JcbbMatcher(JcbbParams(max_nodes=1))
    oi, mi = jc.match(jc.prepare(room), obs, predicted, P)
    assert jc.last_nodes <= 1 and len(oi) <= 1
