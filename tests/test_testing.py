"""The conformance kit catches broken components and passes the built-ins."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import shared_file

from lfcs import testing as kit
from lfcs.errors import InputError
from lfcs.features import ObservedLines
from lfcs.io.logs.jsonl_log import write_jsonl_log
from lfcs.plugins.manager import load_registries
from lfcs.scans.scan import LaserScan, OdometryEvent, ScanEvent

REGISTRIES = load_registries()


# --------------------------------------------------------------- extractors
class WallExtractor:
    """A correct toy extractor: one line through the valid points (TLS fit)."""

    def extract(self, scan):
        from lfcs.noise import point_covariances
        from lfcs.scans.linefit import fit_lines

        valid = scan.valid()
        if valid.sum() < 2:
            return ObservedLines.empty()
        pts = scan.points()
        rho, alpha, cov = fit_lines(pts, point_covariances(scan.ranges[valid], scan.bearings[valid]),
                                    [0, len(pts)])
        u = np.array([np.cos(alpha[0]), np.sin(alpha[0])])
        feet = pts - (pts @ u - rho[0])[:, None] * u
        return ObservedLines(rho, alpha, cov, [len(pts)], feet[:1], feet[-1:])


class Broken(WallExtractor):
    def __init__(self, how):
        self.how = how
        self.rng = np.random.default_rng(0)

    def extract(self, scan):
        good = super().extract(scan)
        if self.how == "mutates":
            scan.ranges.setflags(write=True)
            scan.ranges[:1] = 1.0
            return good
        if not len(good):
            return good
        rho, alpha, cov = good.rho.copy(), good.alpha.copy(), good.covariance.copy()
        if self.how == "zero-cov":
            cov[:] = 0.0
        elif self.how == "indefinite":
            cov[:, 0, 1] = cov[:, 1, 0] = 10 * np.sqrt(cov[:, 0, 0] * cov[:, 1, 1])
        elif self.how == "alpha-unwrapped":
            alpha = alpha + 2 * math.pi
        elif self.how == "negative-rho":
            rho, alpha = -rho, alpha - math.pi
        elif self.how == "random":
            cov = cov * (1.0 + self.rng.uniform(0, 0.1))
        elif self.how == "not-observed-lines":
            return (rho, alpha, cov)
        return ObservedLines(rho, alpha, cov, good.n_points, good.start, good.end)


def test_kit_passes_a_correct_extractor():
    counts = kit.check_line_extractor(WallExtractor())
    assert counts["no-returns"] == 0 and counts["single-wall"] == 1


@pytest.mark.parametrize("how, needle", [
    ("mutates", "modified its input scan"),
    ("zero-cov", "not positive definite"),
    ("indefinite", "not positive definite"),
    ("alpha-unwrapped", "outside [-pi, pi)"),
    ("negative-rho", "rho must be finite and >= 0"),
    ("random", "not deterministic"),
    ("not-observed-lines", "not ObservedLines"),
])
def test_kit_catches_broken_extractors(how, needle):
    with pytest.raises(AssertionError, match=rf"^Broken: .*{__import__('re').escape(needle)}"):
        kit.check_line_extractor(Broken(how))


def test_kit_requires_the_wall_and_empty_on_no_returns():
    class Nothing:
        def extract(self, scan):
            return ObservedLines.empty()

    with pytest.raises(AssertionError, match="single-wall: the wall"):
        kit.check_line_extractor(Nothing())
    assert kit.check_line_extractor(Nothing(), expect_wall=False)["room"] == 0


# ------------------------------------------------------------------ filters
class ZeroingFilter:
    def apply(self, scan, motion=None):
        return scan.with_ranges(np.where(scan.valid(), scan.ranges, 0.0))


class MutatingFilter:
    def apply(self, scan, motion=None):
        scan.ranges.setflags(write=True)
        scan.ranges[scan.ranges > 5] = np.nan
        return scan


class DroppingFilter:
    def apply(self, scan, motion=None):
        r = scan.ranges[scan.valid()]
        return LaserScan(r if r.size else [1.0], scan.angle_min, scan.angle_increment)


@pytest.mark.parametrize("component, needle", [
    (ZeroingFilter(), "rejected beams must be NaN"),
    (MutatingFilter(), "modified its input scan"),
    (DroppingFilter(), "beam geometry changed"),
])
def test_kit_catches_broken_filters(component, needle):
    with pytest.raises(AssertionError, match=needle):
        kit.check_scan_filter(component)


@pytest.mark.parametrize("name", REGISTRIES.scan_filters.names())
def test_builtin_filters_pass(name):
    kit.check_scan_filter(REGISTRIES.scan_filters.create(name))


# -------------------------------------------------------------- log readers
@pytest.fixture
def small_log(tmp_path):
    path = tmp_path / "log.jsonl"
    scan = kit.synthetic_scans()["room"]
    write_jsonl_log(path, [OdometryEvent(0.0, (0.0, 0.0, 0.0)), ScanEvent(0.5, scan),
                           OdometryEvent(1.0, (0.1, 0.0, 0.05))])
    return path


class ListReader:
    def read(self, path):
        from lfcs.io.logs.jsonl_log import read_jsonl_log

        return list(read_jsonl_log(path))


class BackwardsReader:
    def read(self, path):
        yield OdometryEvent(1.0, (0.0, 0.0, 0.0))
        yield OdometryEvent(0.5, (0.0, 0.0, 0.0))


class SilentReader:
    def read(self, path):
        yield OdometryEvent(0.0, (0.0, 0.0, 4.0))  # theta not wrapped either


@pytest.mark.parametrize("component, needle", [
    (ListReader(), "must return an iterator"),
    (BackwardsReader(), "goes backwards"),
    (SilentReader(), "odometry theta"),
])
def test_kit_catches_broken_readers(small_log, component, needle):
    with pytest.raises(AssertionError, match=needle):
        kit.check_log_reader(component, small_log)


def test_kit_requires_input_error_for_missing_files(small_log):
    class NoError:
        def read(self, path):
            yield OdometryEvent(0.0, (0.0, 0.0, 0.0))

    with pytest.raises(AssertionError, match="missing file did not raise InputError"):
        kit.check_log_reader(NoError(), small_log)


def test_builtin_jsonl_reader_passes(small_log):
    assert kit.check_log_reader(REGISTRIES.log_readers.create("jsonl"), small_log) == \
        {"scans": 1, "odometry": 2}


# ----------------------------------------------------- matchers, models, gates
def _builtin(kind):
    registry = getattr(REGISTRIES, kind)
    return [pytest.param(n, id=n) for n in registry.names()]


@pytest.mark.parametrize("name", _builtin("matchers"))
def test_builtin_matchers_pass(name):
    result = kit.check_matcher(REGISTRIES.matchers.create(name))
    assert result["matched"] >= 4


@pytest.mark.parametrize("name", _builtin("motion_models"))
def test_builtin_motion_models_pass(name):
    kit.check_motion_model(REGISTRIES.motion_models.create(name))


@pytest.mark.parametrize("name", _builtin("gates"))
def test_builtin_gates_pass(name):
    assert kit.check_gate(REGISTRIES.gates.create(name))["accepted_at_1_sigma"] is True


@pytest.mark.parametrize("name", _builtin("extractors"))
def test_builtin_extractors_pass(name):
    kit.check_line_extractor(REGISTRIES.extractors.create(name))


class TwiceMatcher:
    def prepare(self, linemap):
        return len(linemap)

    def match(self, prepared, observed, pose, pose_cov):
        k = len(observed)
        return np.r_[np.arange(k), 0], np.r_[np.arange(k) % prepared, 0]


class ShuffledMatcher(TwiceMatcher):
    def match(self, prepared, observed, pose, pose_cov):
        k = len(observed)
        return np.arange(k), (np.arange(k) + 1) % prepared


def test_kit_catches_broken_matchers():
    with pytest.raises(AssertionError, match="matched more than once"):
        kit.check_matcher(TwiceMatcher())
    with pytest.raises(AssertionError, match="were not matched to them"):
        kit.check_matcher(ShuffledMatcher())


class Odometry:
    """Correct composition of odometry increments; ``bug`` breaks one rule."""

    def __init__(self, bug=None):
        self.bug = bug

    def predict(self, pose, cov, odom_from, odom_to):
        from lfcs.geometry import angle_diff, wrap_angle

        c, s = math.cos(odom_from[2]), math.sin(odom_from[2])
        dx, dy = odom_to[0] - odom_from[0], odom_to[1] - odom_from[1]
        local = (c * dx + s * dy, -s * dx + c * dy, angle_diff(odom_to[2], odom_from[2]))
        c, s = math.cos(pose[2]), math.sin(pose[2])
        theta = pose[2] + local[2]
        new = np.array([pose[0] + c * local[0] - s * local[1], pose[1] + s * local[0] + c * local[1],
                        theta if self.bug == "unwrapped" else wrap_angle(theta)])
        new_cov = cov + np.diag([1e-4, 1e-4, 1e-5])
        if self.bug == "asymmetric":
            new_cov = new_cov + np.triu(np.full((3, 3), 1e-3), 1)
        if self.bug == "shrinks":
            new_cov = 0.5 * cov
        if self.bug == "mutates":
            cov += 0.0
            pose[0] += 1.0
        return new, new_cov


def test_kit_passes_and_catches_motion_models():
    kit.check_motion_model(Odometry())
    for bug, needle in (("unwrapped", r"outside \[-pi, pi\)"), ("asymmetric", "not symmetric"),
                        ("shrinks", "shrank the covariance"), ("mutates", "modified its inputs")):
        with pytest.raises(AssertionError, match=needle):
            kit.check_motion_model(Odometry(bug))


def test_kit_catches_broken_gates():
    class Everything:
        def accept(self, innovation, innovation_cov):
            return True

    class FloatGate:
        def accept(self, innovation, innovation_cov):
            return float(innovation @ np.linalg.solve(innovation_cov, innovation) < 5.99)

    class Inverted:
        def accept(self, innovation, innovation_cov):
            d2 = innovation @ np.linalg.solve(innovation_cov, innovation)
            return bool(d2 < 5.99 or 100 < d2 < 1000)

    with pytest.raises(AssertionError, match="1000 sigma was accepted"):
        kit.check_gate(Everything())
    with pytest.raises(AssertionError, match="not bool"):
        kit.check_gate(FloatGate())
    with pytest.raises(AssertionError, match="not monotone"):
        kit.check_gate(Inverted())


# ------------------------------------------------------------- plan readers
@pytest.mark.realdata
def test_builtin_dxf_reader_passes_on_a_real_plan():
    plan = shared_file("dxf/hal9k-hackerspace.dxf")
    assert kit.check_plan_reader(REGISTRIES.plan_readers.create("dxf"), plan)["segments"] > 50


def test_kit_catches_broken_plan_reader(tmp_path):
    from lfcs.mapping.plan import Plan

    class Flat:
        def read(self, path, options):
            if not path.exists():
                raise InputError(path, "no such file")
            plan = Plan.from_segments(np.array([[[0.0, 0.0], [1.0, 0.0]]]))
            object.__setattr__(plan, "segments", plan.segments.reshape(1, 4))
            return plan

    path = tmp_path / "p.txt"
    path.write_text("x")
    with pytest.raises(AssertionError, match=r"finite \(N, 2, 2\)"):
        kit.check_plan_reader(Flat(), path)


def test_synthetic_scans_are_seeded():
    a, b = kit.synthetic_scans(3), kit.synthetic_scans(3)
    assert all(np.array_equal(a[k].ranges, b[k].ranges, equal_nan=True) for k in a)
    assert not np.array_equal(a["room"].ranges, kit.synthetic_scans(4)["room"].ranges)


@pytest.mark.realdata
@pytest.mark.parametrize("name", _builtin("extractors"))
def test_builtin_extractors_pass_on_real_scans(name):
    from itertools import islice

    from lfcs.io.logs.rosbag import read_bag

    events = read_bag(shared_file("bags/intel.bag"))
    scans = [e.scan for e in islice((e for e in events if isinstance(e, ScanEvent)), 60)]
    events.close()
    counts = kit.check_line_extractor(REGISTRIES.extractors.create(name), scans)
    assert len(counts) == 60 and sum(counts.values()) > 60  # Intel's corridors have lines
