"""When odometry and the scan disagree: the step's gross-error component, tried on the scan.

The motion step is a two-component model: the nominal odometry step (tight noise, almost
always right) and a gross error -- a jump, a slip, a driver that lost the sign of the
translation -- whose alternatives a motion model lists with ``alternatives(pose, cov,
odom_from, odom_to[, dt])`` (:meth:`lfcs.localization.motion.odometry.OdometryModel.alternatives`:
the nominal mean with a widened covariance, and the step with its translation reversed).
A Gaussian filter cannot carry the mixture, and widening every step for the rare gross one
costs every log with good odometry its accuracy; so the gross component is tried only on a
scan the nominal prediction does not explain: when the lost-track monitor judges the scan
*suspect* (:meth:`lfcs.localization.monitor.LostTrackMonitor.judge`: NIS, matched fraction,
coverage of the scan's points by the map).  Each alternative is matched and updated like the
nominal prediction -- the matched lines then pull the pose to the one that best explains them
against the map, a scan-to-map alignment -- and :func:`choose` keeps the alternative whose
scan is no longer suspect and whose coverage beats the nominal's by ``margin`` -- after the
gross error in heading alone was tried (``heading_gross``): explained, it is the reference
the position-widened alternatives must beat (:func:`realign`).  The kept
covariance is the alternative's posterior: wide along any direction the scan's lines do not
constrain, so a corridor's axis stays honestly uncertain.

Pure numerics: poses and covariances in, the chosen trial out; metres, radians.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lfcs.geometry import wrap_angle

__all__ = ["Trial", "choose", "correction", "mixture_covariance", "realign", "sign_check",
           "sign_test", "undecided"]


class Trial(NamedTuple):
    """One prediction matched and updated against a scan.

    Attributes
    ----------
    name : str
        ``"nominal"`` or the alternative's name (``"gross"``, ``"reversed"``).
    pose : ndarray, shape (3,)
        Robot pose after the update, metres and radians.
    P : ndarray, shape (3, 3)
    n_match, n_used : int
        Lines matched, and accepted by the gate.
    nis : float
    coverage : float or None
        Fraction of the scan's points on the map at ``pose`` (``None``: not computed).
    suspect : bool or None
        The monitor's verdict (``None``: not judged).
    pairs : tuple or None
        ``(observed index, map index, accepted)`` when the pipeline keeps them.
    correction : float or None
        How far the update moved the pose from the prediction, in its standard deviations:
        ``d^T P_prior^-1 d`` (``None``: not computed).
    used : ndarray of int or None
        Indices of the observed lines the update accepted (``None``: none).
    """

    name: str
    pose: np.ndarray
    P: np.ndarray
    n_match: int
    n_used: int
    nis: float
    coverage: float | None
    suspect: bool | None
    pairs: tuple | None = None
    correction: float | None = None
    used: np.ndarray | None = None


def correction(prior, pose) -> float:
    """``d^T P^-1 d`` of the update ``d = pose - prior_pose`` (heading wrapped).

    ``prior``: ``(pose (3,), P (3, 3))`` of the prediction; ``inf`` when ``P`` is singular.
    """
    d = np.asarray(pose, float) - np.asarray(prior[0], float)
    d[2] = wrap_angle(d[2])
    try:
        return float(d @ np.linalg.solve(np.asarray(prior[1], float), d))
    except np.linalg.LinAlgError:
        return float("inf")


def choose(nominal: Trial, alternatives, margin: float) -> Trial:
    """The trial to keep: the nominal one unless an alternative explains the scan better.

    An alternative replaces the nominal trial when its scan is not suspect and its coverage
    is at least ``margin`` above the nominal's; among several, the highest coverage wins
    (the first on a tie).
    """
    best = nominal
    floor = (nominal.coverage or 0.0) + margin
    for trial in alternatives:
        if trial.suspect is not False or trial.coverage is None:
            continue
        if trial.coverage >= floor and (best is nominal or trial.coverage > best.coverage):
            best = trial
    return best


def realign(nominal: Trial, step, alternatives, trial, margin: float, heading=None,
            heading_margin: float = 0.0) -> Trial:
    """Try a step's alternatives against the scan and :func:`choose` among them.

    The gross error is tried in heading alone first (``heading``: the prediction widened in
    heading only, on a suspect scan): a turn misread moves the scan without moving the
    robot, and the widened position of the other alternatives lets a corridor's walls pull
    the pose along the corridor to a look-alike.  When the heading-only trial is not
    suspect and used a line, it is the reference the other alternatives must beat, by
    ``heading_margin`` of coverage (the sign test's: predictions of one gross component
    against each other), instead of the nominal by ``margin``.

    Parameters
    ----------
    nominal : Trial
        The nominal prediction matched and updated.
    step : tuple
        ``(pose, P, odom_from, odom_to)`` before the prediction.
    alternatives : callable
        ``alternatives(pose, P, odom_from, odom_to) -> [(name, pose, P), ...]``: the motion
        model's.
    trial : callable
        ``trial(name, pose, P) -> Trial``: match, update and judge from a prediction.
    margin : float
        See :func:`choose`.
    heading : (ndarray (3,), ndarray (3, 3)) or None
        The prediction widened in heading only (the motion model's ``heading_gross``).
    heading_margin : float
        The coverage an alternative must add to an explained heading-only trial.
    """
    reference = nominal
    if heading is not None and nominal.suspect:
        turned = trial("gross-heading", np.asarray(heading[0], float),
                       np.asarray(heading[1], float))
        if turned.suspect is not True and turned.n_used > 0:
            reference, margin = turned, heading_margin
    trials = [trial(name, np.asarray(pose, float), np.asarray(P, float))
              for name, pose, P in alternatives(*step)]
    return choose(reference, trials, margin)


def sign_test(nominal: Trial, flipped: Trial, margin: float, decisive: float,
              evidence: float = 0.0) -> Trial:
    """The nominal trial or the sign-flipped one (the step's translation reversed).

    Both predictions carry the nominal noise, so neither can wander to an alias.  The
    flipped one wins when its scan is not suspect and its coverage is ``decisive`` above the
    nominal's, or ``margin`` above it with a prediction whose correction (``correction``) to
    explain the scan is at least ``evidence`` smaller: a scan that cannot tell them apart
    keeps the odometry's sign.
    """
    if choose(nominal, [flipped], decisive) is flipped:
        return flipped
    if choose(nominal, [flipped], margin) is not flipped:
        return nominal
    if nominal.correction is None or flipped.correction is None:
        return flipped
    return flipped if flipped.correction + evidence <= nominal.correction else nominal


def undecided(nominal: Trial, flipped: Trial, margin: float) -> bool:
    """Whether the scan leaves the sign open: the flipped coverage not ``margin`` below."""
    if nominal.coverage is None or flipped.coverage is None:
        return True
    return flipped.coverage > nominal.coverage - margin


def mixture_covariance(P, separation_xy, weight: float = 0.5) -> np.ndarray:
    """``P`` widened, along ``separation_xy`` (2,) metres only, to reach a second hypothesis.

    The two-component mixture ``(1 - w) N(x, P) + w N(x - s, P)`` has the variance
    ``s^T P s / |s|^2 + w (1 - w) |s|^2`` along ``s``; ``P`` gets what it lacks of that (a
    floor, not a sum: a covariance that already spans the separation is kept), shape (3, 3).
    """
    s = np.zeros(3)
    s[:2] = np.asarray(separation_xy, float)
    n2 = float(s @ s)
    P = np.asarray(P, float)
    if n2 == 0.0:
        return P.copy()
    lack = weight * (1.0 - weight) * n2 - float(s @ P @ s) / n2
    return P + max(lack, 0.0) * np.outer(s, s) / n2


def sign_check(nominal: Trial, flipped, trial, params, open_sign: bool):
    """The sign-flip hypothesis of one step tried against the scan.

    Parameters
    ----------
    nominal : Trial
    flipped : (ndarray (3,), ndarray (3, 3)) or None
        The prediction with the step's translation reversed (the motion model's ``flipped``).
    trial : callable
        ``trial(pose, P) -> Trial``: match, update and judge from a prediction.
    params : lfcs.localization.monitor.MonitorParams
        ``sign_margin``, ``realign_margin`` (the decisive margin), ``sign_evidence``.
    open_sign : bool
        The odometry was caught reversing lately (the model's ``sign_suspect``): a scan that
        leaves the sign open (:func:`undecided`) widens the kept covariance to span the
        flipped pose (:func:`mixture_covariance`).

    Returns
    -------
    (Trial, bool)
        The trial to keep, and whether the reversal is beyond doubt: the flipped step won by
        the decisive margin and its lines agree (a correction ``sign_evidence`` smaller); a
        flipped start that only found a better-covered pose by moving far is not taken as
        evidence that the odometry reverses.
    """
    if flipped is None:
        return nominal, False
    other = trial(np.asarray(flipped[0], float), np.asarray(flipped[1], float))
    best = sign_test(nominal, other, params.sign_margin, params.realign_margin,
                     params.sign_evidence)
    if best is not nominal:
        return best, _agrees(nominal, best, params.realign_margin, params.sign_evidence)
    if open_sign and undecided(nominal, other, params.sign_margin):
        best = best._replace(P=mixture_covariance(best.P, best.pose[:2] - other.pose[:2]))
    return best, False


def _agrees(nominal: Trial, flipped: Trial, margin: float, evidence: float) -> bool:
    """Coverage ``margin`` above the nominal's and a correction ``evidence`` smaller."""
    return (flipped.coverage >= (nominal.coverage or 0.0) + margin
            and nominal.correction is not None and flipped.correction is not None
            and flipped.correction + evidence <= nominal.correction)
