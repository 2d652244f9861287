"""Choosing between the nominal prediction and the motion model's gross-error alternatives."""

import math

import numpy as np

from lfcs.localization.monitor import MonitorParams
from lfcs.localization.realign import (Trial, choose, correction, mixture_covariance, realign,
                                      sign_check, sign_test, undecided)


def trial(name, coverage, suspect, x=0.0):
    return Trial(name, np.array([x, 0.0, 0.0]), np.eye(3), 3, 3, 1.0, coverage, suspect)


def test_an_alternative_replaces_the_nominal_only_when_it_explains_the_scan_by_the_margin():
    nominal = trial("nominal", 0.5, True)
    assert choose(nominal, [trial("gross", 0.69, False)], 0.2) is nominal      # not enough
    better = trial("gross", 0.7, False)
    assert choose(nominal, [better], 0.2) is better
    assert choose(nominal, [trial("gross", 0.95, True)], 0.2) is nominal       # still suspect
    assert choose(nominal, [trial("gross", 0.95, None)], 0.2) is nominal       # not judged
    assert choose(nominal, [trial("gross", None, False)], 0.2) is nominal


def test_the_best_alternative_wins_and_the_first_on_a_tie():
    nominal = trial("nominal", 0.3, True)
    a, b, c = trial("gross", 0.8, False), trial("reversed", 0.9, False), trial("x", 0.9, False)
    assert choose(nominal, [a, b, c], 0.1) is b
    assert choose(trial("nominal", None, True), [a], 0.1) is a                 # no coverage


def test_realign_tries_each_alternative_from_the_step():
    seen = []

    def alternatives(pose, P, odom_from, odom_to):
        seen.append((tuple(pose), odom_from, odom_to))
        return [("gross", (1.0, 0.0, 0.0), np.eye(3)), ("reversed", (-1.0, 0.0, 0.0), np.eye(3))]

    def run(name, pose, P):
        return trial(name, 0.9 if pose[0] < 0 else 0.6, False, pose[0])

    best = realign(trial("nominal", 0.4, True), ((0.0, 0.0, 0.0), np.eye(3), "a", "b"),
                   alternatives, run, 0.2)
    assert best.name == "reversed" and best.pose[0] == -1.0
    assert seen == [((0.0, 0.0, 0.0), "a", "b")]


def test_the_heading_alone_is_tried_first_and_the_rest_must_beat_it():
    tried = []

    def run_with(heading_trial):
        def run(name, pose, P):
            tried.append(name)
            if name == "gross-heading":
                return heading_trial
            return trial(name, 0.62 if name == "gross" else 0.5, False, pose[0])
        return run

    def alternatives(pose, P, odom_from, odom_to):
        return [("gross", (1.07, 0.0, 0.0), np.eye(3))]

    step = ((0.0, 0.0, 0.0), np.eye(3), "a", "b")
    heading = ((0.0, 0.0, -0.09), np.eye(3))
    suspect = trial("nominal", 0.15, True)
    # a turn explains the scan (off the map: not judged): the jump must beat it by 0.05
    turned = trial("gross-heading", 0.59, None)
    best = realign(suspect, step, alternatives, run_with(turned), 0.2, heading, 0.05)
    assert best is turned and tried == ["gross-heading", "gross"]
    turned = trial("gross-heading", 0.55, None)
    best = realign(suspect, step, alternatives, run_with(turned), 0.2, heading, 0.05)
    assert best.name == "gross" and best.pose[0] == 1.07
    # a turn still suspect, or one that used no line, leaves the nominal the reference
    for other in (trial("gross-heading", 0.6, True),
                  Trial("gross-heading", np.zeros(3), np.eye(3), 0, 0, 0.0, 0.6, None)):
        best = realign(suspect, step, alternatives, run_with(other), 0.2, heading, 0.05)
        assert best.name == "gross"
    # a scan the nominal does not make suspect (off the map, say) tries no turn first
    tried.clear()
    realign(trial("nominal", 0.1, None), step, alternatives, run_with(turned), 0.2, heading,
            0.05)
    assert tried == ["gross"]


def scored(name, coverage, corr, suspect=False):
    return Trial(name, np.zeros(3), np.eye(3), 3, 3, 1.0, coverage, suspect, None, corr)


def test_the_flipped_step_wins_by_a_decisive_coverage_or_by_coverage_and_lines_together():
    nominal = scored("nominal", 0.6, 1.0)
    decisive = scored("flipped", 0.8, 5.0)              # much better covered: lines aside
    assert sign_test(nominal, decisive, 0.05, 0.2, 0.3) is decisive
    both = scored("flipped", 0.66, 0.5)                 # better covered, smaller correction
    assert sign_test(nominal, both, 0.05, 0.2, 0.3) is both
    assert sign_test(nominal, scored("flipped", 0.66, 0.8), 0.05, 0.2, 0.3) is nominal
    assert sign_test(nominal, scored("flipped", 0.64, 0.0), 0.05, 0.2, 0.3) is nominal
    assert sign_test(nominal, scored("flipped", 0.9, 0.0, True), 0.05, 0.2, 0.3) is nominal


def test_the_correction_is_the_update_in_prior_standard_deviations():
    prior = (np.array([1.0, 2.0, 3.1]), np.diag([0.04, 0.01, 0.01]))
    assert math.isclose(correction(prior, (1.2, 2.0, 3.1)), 1.0)
    # the heading wraps: 3.1 -> -3.1 is 0.083 rad, not 6.2
    assert math.isclose(correction(prior, (1.0, 2.0, -3.1)),
                        (2 * math.pi - 6.2) ** 2 / 0.01, rel_tol=1e-9)
    assert correction((np.zeros(3), np.zeros((3, 3))), (1.0, 0.0, 0.0)) == math.inf


def test_an_open_sign_widens_the_covariance_along_the_separation_only_to_span_it():
    P = np.diag([0.01, 0.0004, 0.001])
    W = mixture_covariance(P, (0.4, 0.0))               # the flipped pose 0.4 m behind, x
    np.testing.assert_allclose(W, np.diag([0.25 * 0.16, 0.0004, 0.001]))
    np.testing.assert_allclose(mixture_covariance(W, (0.4, 0.0)), W)   # a floor, not a sum
    wide = np.diag([1.0, 1.0, 0.1])
    np.testing.assert_allclose(mixture_covariance(wide, (0.3, 0.3)), wide)
    D = mixture_covariance(np.zeros((3, 3)), (0.3, 0.4))
    np.testing.assert_allclose(D[:2, :2], 0.25 * np.outer((0.3, 0.4), (0.3, 0.4)), atol=1e-12)
    assert undecided(scored("nominal", 0.6, 0), scored("flipped", 0.58, 0), 0.05)
    assert not undecided(scored("nominal", 0.6, 0), scored("flipped", 0.5, 0), 0.05)


def test_sign_check_keeps_widens_or_flips_and_says_when_the_reversal_is_beyond_doubt():
    params = MonitorParams()                  # sign_margin 0.05, realign_margin 0.2, 0.1
    nominal = Trial("nominal", np.array([1.0, 0.0, 0.0]), np.diag([1e-3, 1e-3, 1e-4]), 3, 3,
                    1.0, 0.6, False, None, 2.0)

    def at(coverage, corr, x=0.6):
        return lambda pose, P: Trial("flipped", np.array([x, 0.0, 0.0]), P, 3, 3, 1.0,
                                     coverage, False, None, corr)

    step = (np.array([0.6, 0.0, 0.0]), np.diag([1e-3, 1e-3, 1e-4]))
    assert sign_check(nominal, None, at(0.9, 0.0), params, True) == (nominal, False)
    best, sure = sign_check(nominal, step, at(0.9, 0.5), params, False)
    assert best.name == "flipped" and sure                     # covered and the lines agree
    best, sure = sign_check(nominal, step, at(0.9, 5.0), params, False)
    assert best.name == "flipped" and not sure                 # found far from its start
    best, _ = sign_check(nominal, step, at(0.61, 2.0), params, False)
    assert best is nominal                                     # open, but nothing lied yet
    best, _ = sign_check(nominal, step, at(0.61, 2.0), params, True)
    assert best.name == "nominal" and math.isclose(best.P[0, 0], 0.25 * 0.4 ** 2)
    best, _ = sign_check(nominal, step, at(0.3, 2.0), params, True)
    assert best is nominal                                     # the scan rejects the flip
