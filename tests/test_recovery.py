"""Recovery: the state machine, simulated walks, and the real Intel log disturbed."""

import math

import numpy as np
import pytest
from conftest import shared_file
from log_slices import (
    compose,
    corrected_scans,
    distort_odometry,
    kidnap,
    odometry_poses,
    quick_map,
    raw_slice,
    with_odometry,
)

from lfcs.geometry import wrap_angle
from lfcs.simulation import simple as sm
from lfcs.localization.config import PipelineConfig
from lfcs.localization.motion.diffdrive import DiffDriveParams
from lfcs.localization.pipeline import Pipeline
from lfcs.localization.recovery.recover import Recovery, RecoveryParams
from lfcs.plugins.manager import load_registries
from lfcs.scans.scan import ScanEvent

REGS = load_registries()
ROOM = sm.room_map()
PATH = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6), (2, 6), (2, 2)], step=0.05)
MOTION = DiffDriveParams(alpha1=0.02, alpha2=0.002, alpha3=0.01, alpha4=0.0005).model_dump()


def errors(records, truth):
    est = np.array([[r.x, r.y, r.theta] for r in records])
    return np.hypot(*(est[:, :2] - truth[:, :2]).T), np.abs(wrap_angle(est[:, 2] - truth[:, 2]))


def pipeline(linemap, **cfg):
    return Pipeline.from_config(linemap, PipelineConfig(**cfg), REGS)


# ------------------------------------------------------------------ state machine
def test_widening_inflates_step_by_step_then_searches_globally():
    p = RecoveryParams(widen_steps=2, scans_per_step=3, sigma_xy=0.2, sigma_theta_deg=5.0)
    rec = Recovery(p, ROOM)
    P0 = np.diag([1e-4, 1e-4, 1e-5])
    pose, P, lost, _ = rec.after_scan(np.zeros(3), P0, True, True, 0, None, None, None)
    assert rec.mode == "widening" and lost
    assert np.allclose(np.diag(P - P0), [0.04, 0.04, math.radians(5) ** 2])
    assert rec.gate_threshold > 9.22                        # widened beyond 0.99
    for _ in range(2):                                       # the rest of step 1
        _, P1, _, _ = rec.after_scan(pose, P, True, True, 0, None, None, None)
        assert np.array_equal(P1, P)
    _, P2, _, _ = rec.after_scan(pose, P, True, True, 0, None, None, None)   # step 2: 2 sigma
    assert np.allclose(np.diag(P2 - P), [0.16, 0.16, (2 * math.radians(5)) ** 2])
    for _ in range(3):
        rec.after_scan(pose, P2, True, True, 0, None, None, None)
    assert rec.mode == "global"


def test_accepted_scans_in_a_row_end_the_recovery():
    rec = Recovery(RecoveryParams(recovered_scans=3, scans_per_step=100), ROOM)
    P = np.eye(3)
    rec.after_scan(np.zeros(3), P, True, True, 0, None, None, None)
    # accepted, not judged, accepted, suspect: the run of accepted scans starts again
    for suspect in (False, None, False, True, False, False):
        assert rec.after_scan(np.zeros(3), P, False, suspect, 2, None, None, None)[2]
        assert rec.mode == "widening"
    assert not rec.after_scan(np.zeros(3), P, False, False, 2, None, None, None)[2]
    assert rec.mode == "tracking" and rec.gate_threshold is None
    assert [k for k, _ in rec.events] == ["lost", "recovered"]


def test_disabled_does_nothing_and_no_map_means_no_global_search():
    rec = Recovery(RecoveryParams(enabled=False), ROOM)
    P = np.eye(3)
    assert rec.after_scan(np.zeros(3), P, True, True, 0, None, None, None)[1] is P
    empty = Recovery(RecoveryParams(widen_steps=0), ROOM.select(np.zeros(len(ROOM), bool)))
    empty.after_scan(np.zeros(3), P, True, True, 0, None, None, None)
    assert empty.mode == "widening" and not empty.can_search


@pytest.mark.parametrize("bad", [{"sigma_xy": float("nan")}, {"min_score": 1.5},
                                 {"search": {"keep": 0}}, {"typo": 1}])
def test_bad_recovery_config_is_refused(bad):
    with pytest.raises(ValueError):
        RecoveryParams.model_validate(bad)


# ------------------------------------------------------------------ simulated walks
def simulate(seed):
    rng = np.random.default_rng(seed)
    odo = sm.drifting_odometry(PATH, rng=rng)
    return sm.simulate_log(ROOM, PATH, odo, rng=rng, scan_every=2)


def test_simulated_kidnap_recovers_by_global_search():
    events, truth = simulate(3)
    scans = [i for i, e in enumerate(events) if isinstance(e, ScanEvent)]
    k = scans[40]
    jump = np.array([3.0 * math.cos(0.5), 3.0 * math.sin(0.5), math.radians(40)])
    kidnapped = kidnap(events, events[k].t, jump)
    pipe = pipeline(ROOM, filters=[], motion={"name": "diff-drive", "params": MOTION})
    recs = list(pipe.run(kidnapped, initial_pose=truth[0]))
    d, a = errors(recs, truth)
    assert d[41] > 1.0                                      # the jump did throw it off
    # the jump widened the filter's own uncertainty (the motion model's gross error): it
    # coasts until the scans contradict every pose within it, then searches
    assert d[110:].max() < 0.1 and a[110:].max() < math.radians(3)
    assert "relocalized" in [kind for kind, _ in pipe.recovery.events]
    # lost after a tracked start: "lost", never "unconfirmed"; the flag and status agree
    status = [r.status for r in recs]
    assert "lost" in status and "unconfirmed" not in status and status[0] == "tracking"
    assert all(r.lost == (r.status != "tracking") for r in recs)


def test_simulated_global_start_finds_the_pose():
    events, truth = simulate(4)
    # the odometry frame is not the map frame: its first pose is 3 m and 90 deg off
    shift = np.array([3.0, -1.0, math.pi / 2])
    events = [with_odometry(e, compose(shift, odometry_poses(e))) if odometry_poses(e) is not None else e
              for e in events]
    pipe = pipeline(ROOM, filters=[], motion={"name": "diff-drive", "params": MOTION})
    recs = list(pipe.run(events, global_start=True))
    d, a = errors(recs, truth)
    assert recs[0].lost and d[0] > 0.5                       # starts at the odometry pose
    assert d[30:].max() < 0.1 and a[30:].max() < math.radians(3)
    assert not any(r.lost for r in recs[30:])
    # the rows before the pose is confirmed say so: never presented as tracked (nor "lost")
    status = [r.status for r in recs]
    first = status.index("tracking")
    assert first > 0 and set(status[:first]) == {"unconfirmed"}
    assert "unconfirmed" not in status[first:] and all(r.lost for r in recs[:first])


# ------------------------------------------------------------------ the real Intel log
N_SCANS = 400           # about 80 s of the raw log


@pytest.fixture(scope="module")
def intel():
    """A 400-scan stretch of the raw Intel log, a line map of the building and the undisturbed run."""
    raw = shared_file("logs/intel.clf.gz")
    corrected = shared_file("logs/intel-corrected.clf.gz")
    scans = corrected_scans(corrected, math.inf)
    first = scans[:1]
    events = raw_slice(raw, first[0][2], N_SCANS)
    linemap = quick_map(scans, REGS.extractors.create("split-and-merge"))
    pose0 = first[0][1]
    reference = list(pipeline(linemap).run(events, initial_pose=pose0))
    return events, linemap, pose0, reference, scans


def against(records, reference):
    est = np.array([[r.x, r.y, r.theta] for r in records])
    ref = np.array([[r.x, r.y, r.theta] for r in reference])
    return np.hypot(*(est[:, :2] - ref[:, :2]).T), np.abs(wrap_angle(est[:, 2] - ref[:, 2]))


def scan_index(events, k):
    return [i for i, e in enumerate(events) if isinstance(e, ScanEvent)][k]


@pytest.mark.realdata
def test_intel_undisturbed_run_follows_the_corrected_poses(intel):
    events, linemap, pose0, reference, scans = intel
    t = np.array([r.t for r in reference])
    errs = [math.hypot(*(np.array([reference[i].x, reference[i].y]) - pose[:2]))
            for tc, pose, _ in scans if t[0] <= tc <= t[-1]
            for i in [int(np.argmin(np.abs(t - tc)))] if abs(t[i] - tc) < 1e-3]
    assert len(errs) >= 10 and np.mean(errs) < 0.1
    assert not any(r.lost for r in reference)


@pytest.mark.realdata
def test_intel_kidnapped_robot_recovers_within_50_scans(intel):
    events, linemap, pose0, reference, _ = intel
    k = 150
    jump = np.array([3.0 * math.cos(0.5), 3.0 * math.sin(0.5), math.radians(40)])    # 3 m, 40 deg
    pipe = pipeline(linemap)
    recs = list(pipe.run(kidnap(events, events[scan_index(events, k)].t, jump),
                         initial_pose=pose0))
    d, a = against(recs, reference)
    assert d[k] > 2.5
    assert d[k + 50:].max() < 0.1 and a[k + 50:].max() < math.radians(2)


@pytest.mark.realdata
@pytest.mark.parametrize("lie", ["missed turn", "reversed"])
def test_intel_odometry_lying_for_a_stretch_recovers_after_it(intel, lie):
    events, linemap, pose0, reference, _ = intel
    if lie == "missed turn":        # the 30 scans where the robot turns most: odometry sees none
        th = np.unwrap([r.theta for r in reference])
        k0 = 100 + int(np.argmax(np.abs(th[130:350] - th[100:320])))
        change = lambda inc: np.array([inc[0], inc[1], 0.0])             # noqa: E731
    else:                           # driving read as reversing
        k0 = 200
        change = lambda inc: np.array([-inc[0], -inc[1], inc[2]])        # noqa: E731
    k1 = k0 + 30
    t0, t1 = events[scan_index(events, k0)].t, events[scan_index(events, k1)].t
    lying = distort_odometry(events, t0, t1, change)
    # it did lie: a filter that does not test the step's sign strays (the sign test, on by
    # default, catches the reversed stretch itself, so the check is made without it)
    d, a = against(list(pipeline(linemap, monitor={"sign_test": False}).run(
        lying, initial_pose=pose0)), reference)
    assert a[k0:k1 + 50].max() > math.radians(5) or d[k0:k1 + 50].max() > 0.5
    pipe = pipeline(linemap)
    d, a = against(list(pipe.run(lying, initial_pose=pose0)), reference)
    # caught by the motion step's gross-error component (realigned scans) or, failing that,
    # by the recovery (lost); before the gross component it was always the recovery.  The
    # reversed stretch: realigned on suspect scans only it stayed within 0.75 m (was 3.0 m,
    # lost, re-localized 40 scans after) but took 100 scans to come back (was 50); with the
    # sign test on every scan it stays within 0.35 m
    assert pipe.stats.realigned > 0 or "lost" in [kind for kind, _ in pipe.recovery.events]
    settle = k1 + (100 if lie == "reversed" else 50)
    assert d[k0:k1 + 50].max() < (0.5 if lie == "reversed" else math.inf)
    assert d[settle:].max() < 0.1 and a[settle:].max() < math.radians(2)


def walls_seen(events, reference, lo, hi, linemap):
    """Map lines the undisturbed run matched on scans ``lo .. hi - 1``."""
    extractor = REGS.extractors.create("split-and-merge")
    matcher = REGS.matchers.create("mahalanobis-nn")
    prepared = matcher.prepare(linemap)
    scans = [e.scan for e in events if isinstance(e, ScanEvent)]
    seen = set()
    for k in range(lo, hi):
        r = reference[k]
        seen |= set(matcher.match(prepared, extractor.extract(scans[k]), (r.x, r.y, r.theta),
                                  r.cov)[1].tolist())
    return seen


@pytest.mark.realdata
def test_intel_map_missing_walls_for_a_stretch_recovers_after_it(intel):
    events, linemap, pose0, reference, _ = intel
    # the walls seen on scans 250..299 and not after 360 are gone from the map
    gone = sorted(walls_seen(events, reference, 250, 300, linemap)
                  - walls_seen(events, reference, 360, N_SCANS, linemap))
    keep = np.ones(len(linemap), bool)
    keep[gone] = False
    recs = list(pipeline(linemap.select(keep)).run(events, initial_pose=pose0))
    d, a = against(recs, reference)
    assert len(gone) >= 5
    assert np.mean([r.n_matched for r in recs[250:300]]) < np.mean(
        [r.n_matched for r in reference[250:300]]) - 0.5        # the map is wrong there...
    assert d[250:360].max() > 0.1                               # ...and it shows
    assert d[360:].max() < 0.05 and a[360:].max() < math.radians(2)


@pytest.mark.realdata
def test_intel_global_start_reaches_the_same_error(intel):
    events, linemap, pose0, reference, _ = intel
    pipe = pipeline(linemap)
    recs = list(pipe.run(events, global_start=True))
    d, a = against(recs, reference)
    assert recs[0].lost
    assert d[50:].max() < 0.05 and a[50:].max() < math.radians(1)


def test_global_start_on_the_bundled_office_walk(tmp_path):
    from conftest import ROOT, run_cli

    from lfcs.io.logs.jsonl_log import read_jsonl_log
    from lfcs.io.maps.mapjson import read_map

    m = tmp_path / "office.json"
    assert run_cli("convert", ROOT / "maps" / "office.dxf", "--layer-config",
                   ROOT / "maps" / "office-layers.toml", "-o", m, "-q").code == 0
    events = list(read_jsonl_log(ROOT / "maps" / "office-walk.jsonl.gz"))
    truth = np.genfromtxt(ROOT / "maps" / "office-walk-truth.csv", delimiter=",", names=True)
    pipe = pipeline(read_map(m).at_height(2.0))
    recs = list(pipe.run(events, global_start=True))
    err = np.hypot(np.array([r.x for r in recs]) - truth["x"],
                   np.array([r.y for r in recs]) - truth["y"])
    assert recs[0].lost and not any(r.lost for r in recs[10:])
    assert err[10:].max() < 0.05


def _held(linemap, pose, params, scans=6, range_max=5.0):
    """Feed ``scans`` scans seen from ``pose`` to a global search holding that one hypothesis."""
    rec = Recovery(params, linemap)
    rec.start_global()
    rec.hyps, rec.total, rec.constraint = np.array([pose]), np.zeros(1), np.zeros((1, 2, 2))
    rng = np.random.default_rng(5)
    out = []
    for _ in range(scans):
        scan = sm.raycast(linemap, pose, rng=rng, range_max=range_max)
        out.append(rec.after_scan(np.zeros(3), np.eye(3), True, True, 0, None, scan, None))
        if not out[-1][2]:
            break
    return rec, out


def test_a_hypothesis_ambiguous_along_a_corridor_waits_and_one_in_a_room_is_accepted():
    p = RecoveryParams(confirm_scans=2, max_confirm_scans=4, min_score=0.5, margin=0.0)
    corridor = sm.corridor_map(length=60.0)
    rec, out = _held(corridor, (30.0, 1.0, 0.0), p, scans=4)
    assert all(lost for _, _, lost, _ in out)                 # never accepted...
    assert "relocalized" not in [k for k, _ in rec.events]
    assert len(rec.hyps) == 0                                 # ...dropped after 4 scans
    rec, out = _held(ROOM, (3.0, 3.0, 0.3), p, range_max=30.0)
    assert len(out) == 2 and not out[-1][2]                   # accepted at the 2nd scan
    np.testing.assert_allclose(out[-1][0], (3.0, 3.0, 0.3))
    assert [k for k, _ in rec.events] == ["relocalized"]


# ------------------------------------------------------------------ coasting (map gaps)
def test_a_lost_verdict_the_scan_does_not_contradict_coasts():
    rec = Recovery(RecoveryParams(), ROOM)
    P = np.diag([0.01, 0.01, 1e-4])
    pose = np.array([3.0, 3.0, 0.3])
    scan = sm.raycast(ROOM, pose, noise=None)
    out = rec.after_scan(pose, P, True, True, 0, None, scan, None)
    assert not out[2] and rec.mode == "tracking" and rec.coasting      # the track goes on
    assert [k for k, _ in rec.events] == ["coasting"]
    rec.after_scan(pose, P, True, True, 0, None, scan, None)           # one event per span
    assert [k for k, _ in rec.events] == ["coasting"]
    rec.after_scan(pose, P, False, False, 3, None, scan, None)         # the monitor is back
    assert not rec.coasting
    moved = np.array([3.6, 3.0, 0.3])                                  # 0.6 m off: contradicted
    assert rec.after_scan(moved, P, True, True, 0, None, scan, None)[2]
    assert rec.mode == "widening"


def test_coasting_ends_where_the_position_is_no_longer_known():
    rec = Recovery(RecoveryParams(coast_sigma_xy=0.6), ROOM)
    pose = np.array([3.0, 3.0, 0.3])
    scan = sm.raycast(ROOM, pose, noise=None)
    assert not rec.after_scan(pose, np.diag([0.5 ** 2, 0.1, 1e-4]), True, True, 0, None,
                              scan, None)[2]
    assert rec.after_scan(pose, np.diag([0.7 ** 2, 0.1, 1e-4]), True, True, 0, None,
                          scan, None)[2]
    assert rec.mode == "widening"
    off = Recovery(RecoveryParams(), ROOM, max_see_through=None)       # no coasting
    assert off.after_scan(pose, np.diag([0.01, 0.01, 1e-4]), True, True, 0, None, scan, None)[2]


@pytest.fixture(scope="module")
def intel_gap():
    """800 raw Intel scans; the map of the corrected scans of the first 400 only (the rest of
    the stretch drives where it never saw, as in the split-map protocol); the reference run
    on the map of the whole log."""
    from lfcs.localization.mapbuild.build import build_line_map

    raw = shared_file("logs/intel.clf.gz")
    scans = corrected_scans(shared_file("logs/intel-corrected.clf.gz"), math.inf)
    events = raw_slice(raw, scans[0][2], 800)
    extractor = REGS.extractors.create("split-and-merge")
    t_cut = [e.t for e in events if isinstance(e, ScanEvent)][400]
    part = build_line_map((t, extractor.extract(s), pose) for t, pose, s in scans if t <= t_cut)
    reference = list(pipeline(quick_map(scans, extractor)).run(events, initial_pose=scans[0][1]))
    return events, part, scans[0][1], reference


@pytest.mark.realdata
def test_intel_a_map_lacking_the_rest_of_the_route_keeps_the_track(intel_gap):
    events, part, pose0, reference = intel_gap
    pipe = pipeline(part)
    recs = list(pipe.run(events, initial_pose=pose0))
    d, _ = against(recs, reference)
    assert np.mean([r.n_matched for r in recs[400:]]) < 0.5 * np.mean(
        [r.n_matched for r in reference[400:]])              # the map lacks most of it...
    # ...the scans are unexplained, but nothing contradicts the pose: the monitor calls them
    # off the map or the recovery coasts (was: 125 scans lost, widening and global search)
    assert not any(r.lost for r in recs)
    assert d[400:].max() < 0.3


def test_a_jump_beyond_the_tracks_uncertainty_needs_the_track_contradicted():
    from lfcs.linemap import LineMap

    twin = LineMap.from_faces(ROOM.start + (30.0, 0.0), ROOM.end + (30.0, 0.0), ROOM.normal,
                              covariance=ROOM.covariance)
    world = LineMap.concatenate([ROOM, twin])            # two identical rooms 30 m apart
    pose, P = np.array([3.0, 3.0, 0.3]), np.diag([0.3 ** 2, 0.3 ** 2, 1e-4])
    scan = sm.raycast(world, pose, noise=None)           # the robot is in the first room
    p = RecoveryParams(confirm_scans=2, min_score=0.5, margin=0.0)

    def search(linemap, track):
        rec = Recovery(p, linemap)
        rec._reset("global")                             # lost after tracking: trust_filter
        rec.hyps, rec.total = np.array([pose + (30.0, 0.0, 0.0)]), np.zeros(1)
        rec.constraint = np.zeros((1, 2, 2))
        return rec, [rec.after_scan(track, P, True, True, 0, None, scan, None) for _ in range(2)]

    # a map of the twin only: nothing contradicts the track, it only lacks the map: no jump
    rec, out = search(twin, pose)
    assert all(o[2] for o in out) and "relocalized" not in [k for k, _ in rec.events]
    # both rooms mapped, the track 2.1 m off (7 sigma): its scans contradict it, the twin wins
    rec, out = search(world, pose + (1.5, 1.5, 0.0))
    assert not out[-1][2] and [k for k, _ in rec.events] == ["relocalized"]


def test_a_track_lost_after_it_left_the_map_jumps_only_within_its_uncertainty():
    rec = Recovery(RecoveryParams(), ROOM)
    pose, P = np.array([3.0, 3.0, 0.0]), np.diag([0.25, 0.25, 0.01])
    rec.hyps = np.array([[3.5, 3.0, 0.0], [8.0, 6.0, 0.0]])     # near, and 5.8 m away
    rec.seen, rec.filter_through = 1, 0.5                        # the scans contradict it
    assert rec._reachable(pose, P).tolist() == [True, True]      # contradicted: anywhere
    rec.note(None, off_map=True)                                 # it drove off the map
    assert rec.left_map and rec._reachable(pose, P).tolist() == [True, False]
    rec.note(True, off_map=False)                                # suspect: still off it
    assert rec.left_map
    rec.note(False, off_map=False)                               # the map explains a scan
    assert not rec.left_map and rec._reachable(pose, P).tolist() == [True, True]
