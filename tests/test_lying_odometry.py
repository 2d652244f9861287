"""Odometry that lies, on a real log: the suite's reversals and jumps against the undisturbed run.

A 600-scan stretch of the raw Intel log (about two minutes), a quick line map of the building
from its corrected scans (``tests/log_slices.py``), the default pipeline.  The disturbed runs
are compared with the undisturbed one (which follows the corrected poses within centimetres:
``tests/test_recovery.py``).  Before the step's gross-error component
(:mod:`lfcs.localization.realign`) the reversals ended 3.3 m off after a re-localization into
a wrong place (mean 0.32 m, 22 scans lost) and every 0.5 m jump stayed 0.3-0.5 m off for tens
of scans (mean 0.094 m, 5 scans lost).
"""

import math

import numpy as np
import pytest
from conftest import shared_file
from log_slices import corrected_scans, quick_map, raw_slice

from lfcs.geometry import wrap_angle
from lfcs.localization.config import PipelineConfig
from lfcs.localization.motion.faults import jumps, reversals_forward
from lfcs.localization.pipeline import Pipeline
from lfcs.plugins.manager import load_registries

REGS = load_registries()
N_SCANS = 600


def run(linemap, events, pose0, **cfg):
    pipe = Pipeline.from_config(linemap, PipelineConfig(**cfg), REGS)
    return list(pipe.run(events, initial_pose=pose0)), pipe


@pytest.fixture(scope="module")
def intel():
    raw = shared_file("logs/intel.clf.gz")
    scans = corrected_scans(shared_file("logs/intel-corrected.clf.gz"), math.inf)
    events = raw_slice(raw, scans[0][2], N_SCANS)
    linemap = quick_map(scans, REGS.extractors.create("split-and-merge"))
    reference, _ = run(linemap, events, scans[0][1])
    return events, linemap, scans[0][1], reference


def deviation(records, reference):
    est = np.array([[r.x, r.y, r.theta] for r in records])
    ref = np.array([[r.x, r.y, r.theta] for r in reference])
    return np.hypot(*(est[:, :2] - ref[:, :2]).T), np.abs(wrap_angle(est[:, 2] - ref[:, 2]))


@pytest.mark.realdata
def test_reversals_read_as_forward_stay_near_the_undisturbed_run(intel):
    events, linemap, pose0, reference = intel
    recs, pipe = run(linemap, reversals_forward(events), pose0)
    d, a = deviation(recs, reference)
    assert pipe.stats.realigned > 0
    assert "relocalized" not in [kind for kind, _ in pipe.stats.recovery_events]
    assert d.max() < 2.5 and d.mean() < 0.26          # measured 1.66 and 0.20
    assert not any(r.lost for r in recs)


@pytest.mark.realdata
def test_jumps_every_100_scans_are_caught_without_losing_the_track(intel):
    events, linemap, pose0, reference = intel
    recs, pipe = run(linemap, jumps(events, every=100, distance=0.5, seed=0), pose0)
    d, a = deviation(recs, reference)
    assert not any(r.lost for r in recs)
    assert d.mean() < 0.06 and np.percentile(d, 90) < 0.25    # measured 0.035, 0.166
    # without the gross-error component the same jumps stay longer (measured 0.053 m mean;
    # the recovery's widening ends them)
    off, _ = run(linemap, jumps(events, every=100, distance=0.5, seed=0), pose0,
                 monitor={"realign": False})
    assert deviation(off, reference)[0].mean() > 1.3 * d.mean()


def truth_error(records, scans):
    """Mean position error (m) at the corrected poses within the run."""
    t = np.array([r.t for r in records])
    errs = [math.hypot(records[i].x - pose[0], records[i].y - pose[1])
            for tc, pose, _ in scans if t[0] <= tc <= t[-1]
            for i in [int(np.argmin(np.abs(t - tc)))] if abs(t[i] - tc) < 1e-3]
    assert len(errs) >= 30
    return float(np.mean(errs))


@pytest.mark.realdata
def test_good_odometry_loses_nothing_to_the_gross_component(intel):
    events, linemap, pose0, reference = intel
    scans = corrected_scans(shared_file("logs/intel-corrected.clf.gz"), reference[-1].t)
    plain, _ = run(linemap, events, pose0, monitor={"realign": False})
    on, off = truth_error(reference, scans), truth_error(plain, scans)
    assert on < 0.05 and on <= off + 0.005          # measured 0.0351 and 0.0345
