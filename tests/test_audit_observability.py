"""Observability per cell: known answers, Eq. 9, Eqs. 11-18, and agreement with the EKF."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.audit import AuditOptions, SensorModel, audit
from lfcs.audit.observability import (BLIND, DEGENERATE, OBSERVABLE, direction_spread,
                                      observability_matrix, observability_rank,
                                      portion_observations)
from lfcs.audit.visibility import visible_portions
from lfcs.geometry import lines_to_frame_jacobians
from lfcs.linemap import LineMap
from lfcs.noise import line_covariances, point_covariances


def polygon(vertices, inward=True):
    v = np.asarray(vertices, float)
    e = np.roll(v, -1, axis=0)
    d = e - v
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    return LineMap.from_faces(v, e, n if inward else -n)


SENSOR = SensorModel(height=1.0, max_range=10.0)


def test_square_room_is_observable_everywhere():
    result = audit(polygon([(0, 0), (5, 0), (5, 5), (0, 5)]), SENSOR, resolution=0.25)
    assert len(result.cells) > 300
    assert (result.klass == OBSERVABLE).all()
    assert (result.results.rank == 3).all()
    # one scan pins the position to millimetres (26 mm range noise, hundreds of beams)
    assert result.per_cell["weak_std"].max() < 0.01


def test_long_corridor_is_degenerate_along_its_axis_except_near_its_ends():
    corridor = polygon([(0, 0), (60, 0), (60, 2), (0, 2)])
    result = audit(corridor, SENSOR, resolution=0.5)
    x = result.cells[:, 0]
    far = (x > 10.5) & (x < 49.5)          # end walls beyond the 10 m range
    near = (x < 9.0) | (x > 51.0)
    assert (result.klass[far] == DEGENERATE).all()
    assert (result.klass[near] == OBSERVABLE).all()
    weak = np.degrees(result.per_cell["weak_direction"][far])
    assert np.all(np.minimum(weak, 180 - weak) < 1e-6)       # parallel to the walls
    # along the axis the posterior keeps the prior (0.5 m); across it is millimetric
    np.testing.assert_allclose(result.per_cell["std"][far, 0], 0.5, rtol=1e-6)
    assert result.per_cell["std"][far, 1].max() < 0.01
    assert (result.results.rank[far] == 2).all()


def test_a_lone_wall_leaves_the_pose_unobservable():
    wall = LineMap.from_faces([[0.0, 0.0]], [[20.0, 0.0]], [[0.0, 1.0]])
    result = audit(wall, SENSOR, cells=[[10.0, 2.0], [10.0, -2.0], [50.0, 50.0]])
    assert result.klass.tolist() == [DEGENERATE, BLIND, BLIND]
    assert result.results.rank[0, 0] == 2
    assert result.per_cell["weak_direction"][0] == pytest.approx(0.0, abs=1e-9)
    assert result.per_cell["weak_std"][0] == pytest.approx(0.5, rel=1e-6)


def test_narrow_fov_worst_heading():
    room = polygon([(0, 0), (8, 0), (8, 2), (0, 2)])
    sensor = SensorModel(height=1.0, max_range=3.0, fov_deg=90, headings=4)
    result = audit(room, sensor, cells=[[6.5, 1.0]])
    # facing the near end wall (heading 0) is observable; facing away sees only the
    # long walls: the cell is reported at its worst heading, degenerate
    klass = result.results.klass[0]
    headings = sensor.headings_rad()
    assert klass[np.argmin(np.abs(headings))] == OBSERVABLE
    assert klass[np.argmin(np.abs(np.abs(headings) - np.pi))] == DEGENERATE
    assert result.klass[0] == DEGENERATE
    assert 0 < result.per_cell["observable_headings"][0] < 1


def test_information_is_the_inverse_of_line_covariances_of_the_beam_points():
    room = polygon([(0, 0), (6, 0), (6, 4), (0, 4)])
    cell = np.array([[1.5, 1.0]])
    v = visible_portions(room, cell, SENSOR.max_range)
    obs = portion_observations(v, SENSOR, 2)
    step = SENSOR.step
    for i, p in enumerate(obs.portion):
        k = np.arange(math.ceil((v.phi_start[p] + np.pi) / step),
                      math.ceil((v.phi_end[p] + np.pi) / step))
        phi = -np.pi + k * step
        d = v.rho_f[p] / np.cos(phi - v.alpha[p])
        pts = d[:, None] * np.stack([np.cos(phi), np.sin(phi)], -1)
        R = line_covariances(pts, point_covariances(d, phi, SENSOR.noise), [v.alpha[p]])[0]
        np.testing.assert_allclose(obs.covariances()[i], R, rtol=1e-8)
        assert obs.n_beams[i] == k.size


def test_eq9_rank_two_for_parallel_lines_three_otherwise():
    H_par, _ = lines_to_frame_jacobians(np.array([0.0, np.pi]), (0, 0, 0))
    H_cross, _ = lines_to_frame_jacobians(np.array([0.0, np.pi / 2]), (0, 0, 0))
    assert np.linalg.matrix_rank(observability_matrix(H_par.reshape(-1, 3))) == 2
    assert np.linalg.matrix_rank(observability_matrix(H_cross.reshape(-1, 3))) == 3
    # the Gram shortcut agrees, also with a differential-drive linearisation
    A = np.array([[1, 0, -0.1], [0, 1, 0.3], [0, 0, 1.0]])
    for H in (H_par, H_cross):
        rows = H.reshape(-1, 3)
        O = observability_matrix(rows, A)
        assert observability_rank(rows.T @ rows, A) == np.linalg.matrix_rank(O)
    assert observability_rank(np.zeros((3, 3))) == 0


@settings(max_examples=50, deadline=None, derandomize=True)
@given(st.lists(st.lists(st.floats(-10, 10), min_size=1, max_size=6), min_size=1, max_size=5))
def test_direction_spread_is_the_largest_pairwise_angle(groups):
    group = np.concatenate([np.full(len(g), i) for i, g in enumerate(groups)])
    alpha = np.concatenate([np.asarray(g, float) for g in groups])
    got = direction_spread(group, alpha, len(groups))
    for i, g in enumerate(groups):
        a = np.asarray(g, float)
        diff = np.abs(np.mod(a[:, None] - a[None, :] + np.pi / 2, np.pi) - np.pi / 2)
        assert got[i] == pytest.approx(diff.max(), abs=1e-9)


@settings(max_examples=10, deadline=None, derandomize=True)
@given(st.floats(-np.pi, np.pi), st.floats(-30, 30), st.floats(-30, 30))
def test_rigid_motion_rotates_the_information(angle, tx, ty):
    room = polygon([(0, 0), (6, 0), (6, 4), (3, 6), (0, 4)])
    cells = np.array([[1.0, 1.0], [3.0, 2.0], [5.0, 3.5]])
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    move = lambda p: p @ rot.T + (tx, ty)
    moved = LineMap.from_faces(move(room.start), move(room.end), room.normal @ rot.T)
    a = audit(room, SENSOR, cells=cells).results.information[:, 0]
    b = audit(moved, SENSOR, cells=move(cells)).results.information[:, 0]
    T = np.eye(3)
    T[:2, :2] = rot
    # beams sit on a fixed bearing grid, so a rotation moves them on the walls: 2% tolerance
    np.testing.assert_allclose(np.einsum("ij,cjk,lk->cil", T, a, T), b, rtol=0.02,
                               atol=0.02 * np.abs(a).max())


def _simulated_posterior(linemap, pose, prior, rng):
    """EKF posterior after one scan simulated at ``pose`` (E's raycast + line fit + EKF)."""
    from lfcs.localization.ekf import update_lines
    from lfcs.simulation.simple import raycast
    from lfcs.scans.linefit import fit_lines

    n = SENSOR.beams_per_turn
    scan = raycast(linemap, pose, n_beams=n, angle_min=-math.pi, angle_increment=2 * math.pi / n,
                   range_max=SENSOR.max_range, noise=SENSOR.noise, rng=rng)
    ok = np.isfinite(scan.ranges)
    d, phi = scan.ranges[ok], scan.bearings[ok]
    pts = d[:, None] * np.stack([np.cos(phi), np.sin(phi)], -1)
    world = pts + pose[:2]                        # pose heading is 0
    dist = np.abs(world @ np.stack([np.cos(linemap.alpha), np.sin(linemap.alpha)]) - linemap.rho)
    owner = dist.argmin(axis=1)
    # one extracted line per run of consecutive beams on one map line (a wall seen on
    # both sides of the pillar gives two lines, as a split-and-merge extractor would)
    run = np.concatenate([[0], np.cumsum((owner[1:] != owner[:-1])
                                         | (np.diff(phi) > 1.5 * scan.angle_increment))])
    if owner[0] == owner[-1] and phi[0] - scan.angle_min < 1e-9:
        run[run == run[-1]] = 0                   # the run crossing the scan's start and end
    order = np.argsort(run, kind="stable")
    run, owner, pts, d, phi = run[order], owner[order], pts[order], d[order], phi[order]
    _, counts = np.unique(run, return_counts=True)
    keep = np.repeat(counts >= 2, counts)
    run, owner, pts, d, phi = run[keep], owner[keep], pts[keep], d[keep], phi[keep]
    _, first, counts = np.unique(run, return_index=True, return_counts=True)
    lines = owner[first]
    offsets = np.concatenate([[0], np.cumsum(counts)])
    rho, alpha, R = fit_lines(pts, point_covariances(d, phi, SENSOR.noise), offsets)
    x0 = np.asarray(pose) + rng.normal(0, 0.05, 3) * [1, 1, 0.1]
    out = update_lines(x0, prior, np.stack([rho, alpha], -1), R, linemap.rho[lines],
                       linemap.alpha[lines])
    return out.P


@pytest.mark.parametrize("pose", [(2.0, 1.5, 0.0), (7.0, 6.0, 0.0), (5.0, 5.0, 0.0)])
def test_predicted_covariance_agrees_with_the_ekf_after_simulated_scans(pose):
    """Audit prediction vs EKF posterior, within 20% on each eigenvalue.

    Uses helper E's ``lfcs.simulation.simple.raycast`` (noisy 360 degree scan on the
    audit's beam grid), ``lfcs.scans.linefit.fit_lines`` (one line per run of
    consecutive beams on one map line, each point given to the nearest map
    line) and ``lfcs.localization.ekf.update_lines`` (sequential Joseph-form updates from
    the stated prior ``AuditOptions().prior()``), averaged over 20 simulated
    scans.  Measured agreement: within 3%.
    """
    from lfcs.simulation.simple import room_map

    room = room_map(10.0, 8.0, pillars=((6.5, 5.0, 0.6),))
    options = AuditOptions(min_points=2)
    prior = options.prior()
    predicted = audit(room, SENSOR, options, cells=[pose[:2]]).results.posterior[0, 0]
    rng = np.random.default_rng(5)
    simulated = np.mean([_simulated_posterior(room, np.array(pose), prior, rng)
                         for _ in range(20)], axis=0)
    ev_pred, ev_sim = np.linalg.eigvalsh(predicted), np.linalg.eigvalsh(simulated)
    np.testing.assert_allclose(ev_pred, ev_sim, rtol=0.2)


def test_parallel_jobs_give_the_same_results():
    from lfcs.audit.distribute import audit_cells

    room = polygon([(0, 0), (12, 0), (12, 3), (6, 3), (6, 9), (0, 9)])
    g = np.arange(0.25, 12, 0.5)
    cells = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    cells = cells[((cells[:, 1] < 3) | (cells[:, 0] < 6)) & (cells[:, 1] < 9)]
    one = audit_cells(room, cells, SENSOR, cells_per_block=16)
    two = audit_cells(room, cells, SENSOR, jobs=2, cells_per_block=16)
    np.testing.assert_array_equal(one.information, two.information)
    np.testing.assert_array_equal(one.klass, two.klass)
    assert (one.klass == OBSERVABLE).all()        # an L-shaped room, 10 m range


@pytest.mark.parametrize("with_map", [False, True])
def test_posterior_is_sequential_kalman_updates_with_the_audited_lines(with_map):
    """The one-scan posterior equals E's sequential EKF updates (``lfcs.localization.ekf.update_lines``)
    with the audit's own lines and covariances, with and without map covariances."""
    from lfcs.localization.ekf import update_lines
    from lfcs.simulation.simple import room_map

    room = room_map(10.0, 8.0, sigma_rho=0.01 if with_map else 0.0,
                    sigma_alpha=0.002 if with_map else 0.0)
    options = AuditOptions(map_covariance=with_map)
    cell = np.array([[3.0, 2.5]])
    v = visible_portions(room, cell, SENSOR.max_range)
    obs = portion_observations(v, SENSOR, options.min_points)
    pose = np.array([3.0, 2.5, 0.0])
    z = np.stack([v.rho_f[obs.portion], obs.alpha], -1)          # noiseless, heading 0
    ekf = update_lines(pose, options.prior(), z, obs.covariances(), room.rho[obs.line],
                       room.alpha[obs.line], room.covariance[obs.line])
    predicted = audit(room, SENSOR, options, cells=cell).results.posterior[0, 0]
    np.testing.assert_allclose(predicted, ekf.P, rtol=1e-6, atol=1e-12)
    if with_map:   # the map's uncertainty makes the posterior larger than the sensor alone
        alone = audit(room, SENSOR, cells=cell).results.posterior[0, 0]
        assert np.trace(predicted) > 1.5 * np.trace(alone)


def test_heading_windows_by_prefix_sums_equal_direct_sums():
    from lfcs.audit.observability import _prefix_window_sums, _window_sums

    room = polygon([(0, 0), (9, 0), (9, 5), (4, 7), (0, 5)])
    sensor = SensorModel(height=1.0, fov_deg=200, headings=5)
    v = visible_portions(room, np.array([[2.0, 2.0], [6.5, 1.5]]), sensor.max_range)
    obs = portion_observations(v, sensor, 2)
    k0 = np.ceil((v.phi_start + np.pi) / sensor.step).astype(np.int64)
    k1 = np.ceil((v.phi_end + np.pi) / sensor.step).astype(np.int64)
    lo = np.zeros(obs.portion.size, np.int64)
    hi = np.zeros(obs.portion.size, np.int64)
    # rebuild each observation's window from its beam count and portion
    win = sensor.windows()
    n = sensor.beams_per_turn
    for i, (p, h) in enumerate(zip(obs.portion, obs.heading)):
        for m in range(-1, 3):
            a, b = max(k0[p], win[h, 0] + m * n), min(k1[p], win[h, 1] + m * n)
            if b - a == obs.n_beams[i] and b > a:
                lo[i], hi[i] = a, b
    direct = _window_sums(v, sensor, obs.portion, lo, hi)
    prefix = _prefix_window_sums(v, sensor, k0, k1, obs.portion, lo, hi)
    for d, q, got in zip(direct, prefix, (obs.A, obs.B, obs.C)):
        np.testing.assert_allclose(q, d, rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(got, d, rtol=1e-9, atol=1e-6)
    assert len(set(obs.heading)) > 1
