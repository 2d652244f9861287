"""``lfcs.localize``: every key of the pipeline config changes what it does."""


import numpy as np
import pytest

import lfcs
from lfcs.errors import InputError
from lfcs.simulation import simple as sm
from lfcs.localization.config import PipelineConfig
from lfcs.localization.motion.diffdrive import DiffDriveParams
from lfcs.localization.pipeline import RunStats
from lfcs.plugins.manager import load_registries
from lfcs.scans.scan import OdometryEvent

ROOM = sm.room_map()
PATH = sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6)], step=0.05)
MOTION = DiffDriveParams(alpha1=0.02, alpha2=0.002, alpha3=0.01, alpha4=0.0005).model_dump()


@pytest.fixture(scope="module")
def registries():
    return load_registries()


@pytest.fixture(scope="module")
def events():
    rng = np.random.default_rng(3)
    odo = sm.drifting_odometry(PATH, rng=rng)
    evs, _ = sm.simulate_log(ROOM, PATH, odo, rng=rng, scan_every=2)
    return evs


def run(registries, events, **cfg):
    config = PipelineConfig(**{"filters": [], "motion": {"name": "diff-drive", "params": MOTION},
                               **cfg})
    return list(lfcs.localize(ROOM, events, config, registries=registries))


def first_cov(records):
    return records[0].cov


def test_localize_is_a_generator_of_estimates_with_stats(registries, events):
    stats = RunStats()
    gen = lfcs.localize(ROOM, iter(events), PipelineConfig(filters=[]), registries=registries,
                        stats=stats)
    first = next(gen)
    assert stats.scans == 1 and first.n_extracted > 0
    rest = list(gen)
    assert stats.scans == 1 + len(rest) and stats.matched > 0


def test_ekf_initial_covariance_is_honoured(registries, events):
    wide = run(registries, events[:3], ekf={"initial_covariance": [4, 4, 1]})
    default = run(registries, events[:3])
    # the first scan corrects most of it, but a wider prior stays wider (exactly equal
    # covariances would mean the key was ignored)
    assert not np.array_equal(first_cov(wide), first_cov(default))
    assert first_cov(wide)[0, 0] > first_cov(default)[0, 0]


def test_ekf_update_mode_is_honoured(registries, events):
    seq = run(registries, events, ekf={"update": "sequential"})
    batch = run(registries, events, ekf={"update": "batch"})
    assert len(seq) == len(batch)
    assert any(a.x != b.x for a, b in zip(seq, batch))


def test_sensor_offset_is_honoured(registries, events):
    moved = run(registries, events, sensor={"x": 0.3})
    assert any(abs(a.x - b.x) > 1e-6 for a, b in zip(moved, run(registries, events)))


def test_monitor_is_honoured(registries, events):
    strict = run(registries, events, monitor={"probability": 1e-9, "consecutive": 1},
                 recovery={"enabled": False})
    assert all(r.lost for r in strict[5:])
    assert not any(r.lost for r in run(registries, events)[5:])


def test_log_on_time_backwards_is_honoured(registries, events):
    late = [*events[:6], OdometryEvent(events[0].t - 1.0, (0.0, 0.0, 0.0)), *events[6:]]
    stats = RunStats()
    list(lfcs.localize(ROOM, late, PipelineConfig(filters=[]), registries=registries,
                       stats=stats))
    assert stats.skipped_backwards == 1
    with pytest.raises(InputError, match="timestamps go backwards"):
        run(registries, late, log={"on_time_backwards": "error"})


@pytest.mark.parametrize("key, value", [
    ("gate", {"params": {"probability": 0.5}}),
    ("matcher", {"params": {"probability": 0.5}}),
    ("extractor", {"params": {"min_points": 40}}),
    ("motion", {"name": "diff-drive",
                "params": {"alpha1": 0.5, "alpha2": 0.5, "alpha3": 0.5, "alpha4": 0.5}}),
    ("filters", [{"name": "range-gate", "params": {"max_range": 2.0}}]),
])
def test_component_parameters_are_honoured(registries, events, key, value):
    a, b = run(registries, events), run(registries, events, **{key: value})
    assert len(a) == len(b)
    def summary(r):
        return (r.x, r.y, r.theta, r.n_extracted, r.n_matched, r.n_used)

    assert any(summary(x) != summary(y) for x, y in zip(a, b)), key
