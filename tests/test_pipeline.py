"""Simulated runs with known truth, and the runner's bad-input policies."""

import math

import numpy as np
import pytest

from lfcs.components import Component
from lfcs.errors import InputError, PluginError
from lfcs.gating import chi2_quantile
from lfcs.linemap import LineMap
from lfcs.simulation import simple as sm
from lfcs.localization.config import PipelineConfig, build_components
from lfcs.localization.motion.diffdrive import DiffDriveParams
from lfcs.localization.pipeline import Pipeline, guarded_events
from lfcs.plugins.manager import load_registries
from lfcs.scans.scan import OdometryEvent, ScanEvent

ROOM = sm.room_map()
PATH = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6), (2, 6)], step=0.05)
P0 = np.diag([0.3**2, 0.3**2, 0.1**2])
# the filter's odometry noise: the simulator's random part (sm.drifting_odometry defaults)
MOTION = DiffDriveParams(alpha1=0.02, alpha2=0.002, alpha3=0.01, alpha4=0.0005).model_dump()


@pytest.fixture(scope="module")
def registries():
    return load_registries()


def make_pipeline(registries, linemap=ROOM, **cfg):
    config = PipelineConfig(filters=[], motion={"name": "diff-drive", "params": MOTION},
                            **cfg)
    return Pipeline.from_config(linemap, config, registries)


def simulate(seed, offset=(0.0, 0.0, 0.0), path=PATH):
    rng = np.random.default_rng(seed)
    odo = sm.drifting_odometry(path, rng=rng)
    events, truth = sm.simulate_log(ROOM, path, odo, rng=rng, scan_every=2, offset=offset)
    return rng, events, truth


def errors(records, truth):
    est = np.array([[r.x, r.y, r.theta] for r in records])
    err = est - truth
    err[:, 2] = (err[:, 2] + math.pi) % (2 * math.pi) - math.pi
    return err


def test_converges_beats_odometry_and_is_consistent(registries):
    """Monte Carlo NEES test (Bar-Shalom, Li, Kirubarajan, Sec. 5.4.2).

    M runs with independent noise and an initial error drawn from P0.  At each
    scan k the average NEES over the runs, eps_k, is a chi-square with 3M dof
    divided by M when the filter is consistent; its two-sided 95% band is
    [chi2_q(0.025, 3M) / M, chi2_q(0.975, 3M) / M].  The mean of eps_k (after
    the first 5 scans, while the initial error is being corrected) must lie in
    the band, and at least 90% of the eps_k inside it.
    """
    runs = 10
    nees, err_filter, err_odom, first = [], [], [], []
    for seed in range(runs):
        rng, events, truth = simulate(seed)
        start = truth[0] + rng.multivariate_normal(np.zeros(3), P0)
        recs = list(make_pipeline(registries).run(events, initial_pose=start, initial_cov=P0))
        assert len(recs) == len(truth)
        err = errors(recs, truth)
        nees.append([e @ np.linalg.solve(r.cov, e) for e, r in zip(err, recs)])
        err_filter.append(np.hypot(err[:, 0], err[:, 1]))
        odo = np.array([e.odom_pose for e in events if isinstance(e, ScanEvent)])
        err_odom.append(np.hypot(*(odo[:, :2] - truth[:, :2]).T))
        first.append(np.hypot(*(start[:2] - truth[0, :2])))
    err_filter, err_odom = np.array(err_filter), np.array(err_odom)
    # converged: after 5 scans the error is a few millimetres, from ~0.3 m initially
    assert np.mean(first) > 0.15 and err_filter[:, 5:].max() < 0.03
    # far below odometry's drift (tens of centimetres to metres at the end)
    assert err_filter[:, 5:].mean() < 0.05 * err_odom[:, 5:].mean()
    eps = np.array(nees).mean(axis=0)[5:]
    lo, hi = chi2_quantile(0.025, 3 * runs) / runs, chi2_quantile(0.975, 3 * runs) / runs
    assert lo <= eps.mean() <= hi, (lo, eps.mean(), hi)
    assert np.mean((eps >= lo) & (eps <= hi)) >= 0.9


@pytest.mark.parametrize("mode", ["sequential", "batch"])
def test_both_update_schemes_converge(registries, mode):
    rng, events, truth = simulate(42)
    pipe = make_pipeline(registries, ekf={"update": mode})
    recs = list(pipe.run(events, initial_pose=truth[0] + [0.25, -0.2, 0.06], initial_cov=P0))
    err = errors(recs, truth)
    assert np.abs(err[5:, :2]).max() < 0.03 and np.abs(err[5:, 2]).max() < 0.02
    assert pipe.stats.matched > 2 * len(recs) and not any(r.lost for r in recs)
    assert all(np.allclose(r.cov, r.cov.T) and np.linalg.eigvalsh(r.cov).min() > 0 for r in recs)


def test_sensor_offset_on_the_robot(registries):
    mount = (0.3, -0.1, 0.05)
    _, events, truth = simulate(3, offset=mount)
    right = make_pipeline(registries, sensor={"x": mount[0], "y": mount[1], "theta": mount[2]})
    wrong = make_pipeline(registries)
    e_right = errors(list(right.run(events, initial_pose=truth[0], initial_cov=P0)), truth)
    e_wrong = errors(list(wrong.run(events, initial_pose=truth[0], initial_cov=P0)), truth)
    assert np.abs(e_right[5:, :2]).max() < 0.03
    assert np.abs(e_wrong[5:, 2]).mean() > 0.03          # the 0.05 rad mount is missed


def test_initial_pose_defaults_to_the_first_odometry_pose(registries):
    _, events, truth = simulate(4)
    recs = list(make_pipeline(registries).run(events))
    first_odom = next(e for e in events if isinstance(e, OdometryEvent)).pose
    assert np.hypot(recs[0].x - first_odom[0], recs[0].y - first_odom[1]) < 0.05


def test_timestamps_going_backwards_skip_and_count_or_error(registries):
    _, events, truth = simulate(5)
    events = list(events)
    bad = events[:40] + [OdometryEvent(events[10].t, (0.0, 0.0, 0.0))] + events[40:]
    pipe = make_pipeline(registries)
    recs = list(pipe.run(bad, initial_pose=truth[0]))
    assert pipe.stats.skipped_backwards == 1 and len(recs) == len(truth)
    strict = make_pipeline(registries, log={"on_time_backwards": "error"})
    with pytest.raises(InputError, match="backwards"):
        list(strict.run(bad, initial_pose=truth[0]))


def test_nan_ranges_are_counted_and_ignored(registries):
    scan = sm.raycast(ROOM, (2.0, 2.0, 0.0), rng=np.random.default_rng(0))
    r = scan.ranges.copy()
    r[::3] = np.nan
    all_nan = scan.with_ranges(np.full(len(r), np.nan))
    events = [OdometryEvent(0.0, (2.0, 2.0, 0.0)), ScanEvent(0.1, scan.with_ranges(r)),
              ScanEvent(0.2, all_nan)]
    pipe = make_pipeline(registries)
    recs = list(pipe.run(events))
    assert pipe.stats.nan_beams == int(np.isnan(r).sum()) + len(r)
    assert recs[0].n_matched >= 2 and recs[1].n_extracted == 0
    assert (recs[1].x, recs[1].y) == (recs[0].x, recs[0].y)


def test_scans_before_any_pose_are_skipped(registries):
    scan = sm.raycast(ROOM, (2.0, 2.0, 0.0), noise=None)
    pipe = make_pipeline(registries)
    recs = list(pipe.run([ScanEvent(0.0, scan), OdometryEvent(0.1, (2.0, 2.0, 0.0)),
                          ScanEvent(0.2, scan)]))
    assert len(recs) == 1 and pipe.stats.skipped_no_pose == 1 and pipe.stats.scans == 2


def test_lost_track_is_flagged(registries):
    _, events, truth = simulate(6)
    pipe = make_pipeline(registries, monitor={"consecutive": 5}, recovery={"enabled": False})
    # start 2.5 m away with a confident covariance: nothing matches any more
    recs = list(pipe.run(events, initial_pose=truth[0] + [2.5, 1.5, 0.0],
                         initial_cov=np.diag([1e-4, 1e-4, 1e-5])))
    lost = [r.lost for r in recs]
    assert not any(lost[:4]) and all(lost[5:20]) and pipe.stats.lost_scans >= 15


class Boom:
    def apply(self, scan, motion=None):
        raise ZeroDivisionError("kaboom")

    def extract(self, scan):
        raise ValueError("bad extractor")

    def prepare(self, linemap):
        return None

    def match(self, prepared, observed, pose, cov):
        raise KeyError("bad matcher")

    def predict(self, pose, cov, a, b):
        raise RuntimeError("bad motion")

    def accept(self, nu, S):
        raise TypeError("bad gate")


@pytest.mark.parametrize("slot, needle", [
    ("filters", "scan filter 'boom' raised ZeroDivisionError: kaboom"),
    ("extractor", "extractor 'boom' raised ValueError: bad extractor"),
    ("matcher", "matcher 'boom' raised KeyError"),
    ("motion", "motion model 'boom' raised RuntimeError: bad motion"),
    ("gate", "gate 'boom' raised TypeError: bad gate")])
def test_a_plugin_that_raises_becomes_a_plugin_error_naming_it(registries, slot, needle):
    comps = build_components(PipelineConfig(filters=[]), registries)
    kind = {"filters": "scan filter", "motion": "motion model"}.get(slot, slot)
    bad = Component("boom", kind, "my-plugin", Boom())
    if slot == "filters":
        comps.filters = [bad]
    else:
        setattr(comps, slot, bad)
    _, events, truth = simulate(7, path=PATH[:30])
    with pytest.raises(PluginError) as info:
        list(Pipeline(ROOM, comps).run(events))
    assert "plugin 'my-plugin'" in str(info.value) and needle in str(info.value)


def test_a_reader_that_raises_is_named():
    def broken():
        yield OdometryEvent(0.0, (0.0, 0.0, 0.0))
        raise IndexError("list index out of range")

    with pytest.raises(PluginError, match="log reader 'weird' raised IndexError"):
        list(guarded_events(broken(), Component("weird", "log reader", "weird-plugin", None)))

    def truncated():
        yield OdometryEvent(0.0, (0.0, 0.0, 0.0))
        raise InputError("log.clf", "line 3: truncated FLASER record")

    # the reader's own clear InputError passes through unchanged
    with pytest.raises(InputError, match="line 3: truncated"):
        list(guarded_events(truncated(), Component("carmen", "log reader", "p", None)))


def _faces(segments):
    """``[(start, end, normal), ...]`` as a LineMap."""
    start, end, normal = (np.array([s[i] for s in segments], float) for i in range(3))
    return LineMap.from_faces(start, end, normal)


# two 10 x 8 m rooms side by side, a 2 m doorway between them; the map has room A only
ROOM_A = [((0, 0), (10, 0), (0, 1)), ((10, 8), (0, 8), (0, -1)), ((0, 8), (0, 0), (1, 0)),
          ((10, 0), (10, 3), (-1, 0)), ((10, 5), (10, 8), (-1, 0))]
ROOM_B = [((10, 0), (20, 0), (0, 1)), ((20, 8), (10, 8), (0, -1)), ((20, 0), (20, 8), (-1, 0)),
          ((10, 3), (10, 0), (1, 0)), ((10, 8), (10, 5), (1, 0))]


@pytest.mark.parametrize("off_map", [True, False])
def test_driving_off_the_map_is_not_lost_and_the_map_takes_over_again(registries, off_map):
    path = sm.waypoint_trajectory([(3, 4), (16, 4), (16, 2.5), (3, 2.5)], step=0.05)
    rng = np.random.default_rng(1)
    odo = sm.drifting_odometry(path, rng=rng)
    events, truth = sm.simulate_log(_faces(ROOM_A + ROOM_B), path, odo, rng=rng, scan_every=2)
    pipe = make_pipeline(registries, _faces(ROOM_A), monitor={"off_map": off_map},
                         recovery={"enabled": False})
    recs = list(pipe.run(events, initial_pose=truth[0], initial_cov=np.diag([1e-3, 1e-3, 1e-4])))
    err = np.hypot(*(np.array([[r.x, r.y] for r in recs]) - np.asarray(truth)[:, :2]).T)
    assert err.max() < 0.5 and err[-1] < 0.05      # odometry alone in room B, the map after
    lost = sum(r.lost for r in recs)
    if off_map:
        assert lost == 0        # room B's beams cross no mapped wall: off the map, not lost
    else:
        assert lost > len(recs) // 3                 # every scan facing room B was "lost"


def _room_b_errors(registries, scan_step, drift):
    path = sm.waypoint_trajectory([(3, 4), (16, 4), (16, 2.5), (3, 2.5)], step=0.05)
    rng = np.random.default_rng(1)
    odo = sm.drifting_odometry(path, rng=rng, heading_drift=drift)
    events, truth = sm.simulate_log(_faces(ROOM_A + ROOM_B), path, odo, rng=rng, scan_every=2)
    pipe = make_pipeline(registries, _faces(ROOM_A), monitor={"scan_step": scan_step},
                         recovery={"enabled": False})
    recs = list(pipe.run(events, initial_pose=truth[0], initial_cov=np.diag([1e-3, 1e-3, 1e-4])))
    est = np.array([[r.x, r.y, r.theta] for r in recs])
    in_b = np.asarray(truth)[:, 0] > 10.5
    err = np.hypot(*(est[:, :2] - np.asarray(truth)[:, :2]).T)
    return err[in_b], err, pipe.stats, recs


def test_off_the_map_the_previous_scans_lines_measure_the_step(registries):
    # odometry that drifts 0.1 rad per metre: in room B (no map) the heading error turns
    # into a lateral one; the unmapped walls, seen by consecutive scans, hold the heading
    b_on, err_on, stats_on, recs = _room_b_errors(registries, True, 0.1)
    b_off, err_off, stats_off, _ = _room_b_errors(registries, False, 0.1)
    assert stats_off.scan_steps == 0 and stats_on.scan_steps > 50
    assert b_off.max() > 0.5                      # odometry alone: half a metre off and more
    assert b_on.max() < 0.5 * b_off.max()         # the measured step: far less
    assert err_on[-1] < 0.05 and not any(r.lost for r in recs)   # the map takes over again


def test_the_measured_step_leaves_good_odometry_alone(registries):
    b_on, err_on, _, _ = _room_b_errors(registries, True, 0.0)
    b_off, err_off, _, _ = _room_b_errors(registries, False, 0.0)
    assert b_on.max() < max(0.3, 1.5 * b_off.max()) and err_on[-1] < 0.05
