"""Choosing between the nominal prediction and the motion model's gross-error alternatives."""

import numpy as np

from lfcs.localization.realign import Trial, choose, realign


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
