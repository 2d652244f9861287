"""The pipeline's trials of the motion model's other predictions (:mod:`lfcs.localization.realign`).

:class:`Alternatives` is the part of :class:`~lfcs.localization.pipeline.Pipeline` that
tries, on one scan, predictions other than the nominal odometry step: the step with its
translation reversed on every scan whose step translates (:meth:`Alternatives._sign_test`,
the sign-flip hypothesis), the gross-error alternatives on a suspect scan
(:meth:`Alternatives._realign`), and, on a scan off the map, the step measured by the
scan's lines against a key scan's (:meth:`Alternatives._scan_step`,
:mod:`lfcs.localization.scan_step`).  The choices themselves are pure functions of
:mod:`lfcs.localization.realign`; this mixin only calls the components (the motion model,
the matcher through ``_trial``) and counts.
"""

from __future__ import annotations

import numpy as np

from lfcs.localization.ekf import line_table, update_indexed
from lfcs.localization.realign import realign, sign_check
from lfcs.localization.scan_step import (KeyScan, absolute_pose, key_lines_map, predict_relative,
                                         unexplained)
from lfcs.localization.se2 import between, frame_rotation

__all__ = ["Alternatives"]


class Alternatives:
    """Mixin of :class:`~lfcs.localization.pipeline.Pipeline` (uses its ``motion``,
    ``monitor_params``, ``stats``, ``_trial``, ``_context``, ``_sensor``, ``_predict``)."""

    def _sign_test(self, nominal, observed, scan, t, step, monitor, velocity):
        """The step with its translation reversed against the nominal (:func:`sign_check`)."""
        model, extra = self.motion, ({"dt": step[4]} if self._uses_dt else {})
        if not hasattr(model.obj, "flipped"):
            return nominal
        best, decisive = sign_check(
            nominal, model.call("flipped", *step[:4], t=t, **extra),
            lambda pose, P: self._trial_at("flipped", observed, scan, t, pose, P, monitor,
                                           velocity),
            self.monitor_params, bool(getattr(model.obj, "sign_suspect", False)))
        self.stats.realigned += best.name != "nominal"       # not a mere widening
        if decisive and hasattr(model.obj, "gross_error"):    # a driver that lost the sign
            model.call("gross_error", best.name, t=t)
        return best

    def _trial_at(self, name, observed, scan, t, pose, P, monitor, velocity):
        """:meth:`_trial` with the context of the prediction ``pose``, ``P``."""
        context = self._context(t, self._sensor(pose, P), velocity)
        return self._trial(name, observed, scan, t, pose, P, monitor, context)

    def _realign(self, nominal, observed, scan, t, step, monitor, velocity):
        """The motion model's alternatives to the nominal trial (:func:`realign`)."""
        extra = {"dt": step[4]} if self._uses_dt else {}

        def alternatives(pose, P, odom_from, odom_to):
            alts = self.motion.call("alternatives", pose, P, odom_from, odom_to, t=t, **extra)
            if self._fallback is not None:     # the nominal a realign replaced: carried on
                alts = [*alts, ("undo", *self._predict(*self._fallback, odom_from, odom_to, t,
                                                       step[4]))]
            return alts

        def trial(name, pose, P):
            return self._trial_at(name, observed, scan, t, pose, P, monitor, velocity)

        model, p = self.motion, self.monitor_params
        heading = (model.call("heading_gross", *step[:4], t=t, **extra)
                   if hasattr(model.obj, "heading_gross") else None)   # realign's to try
        best = realign(nominal, step[:4], alternatives, trial, p.realign_margin, heading,
                       p.sign_margin)
        self._fallback = None if best.name in ("nominal", "undo") else (nominal.pose, nominal.P)
        if best is not nominal:
            self.stats.realigned += 1
            if hasattr(model.obj, "gross_error"):    # it may distrust the odometry
                model.call("gross_error", best.name, t=t)
        return best

    def _wants_scan_step(self) -> bool:
        """Whether a scan off the map measures its pose against the key scan: the track is
        tracked and a key scan left lines the map did not explain."""
        return self.monitor_params.scan_step and self._key is not None and self._tracked()

    def _tracked(self) -> bool:
        rec = self.recovery
        return rec is None or (rec.mode == "tracking" and rec.trust_filter)

    def _remember(self, pose, P, observed) -> None:
        """After a scan: carry the key scan on when the step was measured against it and the
        map corrected nothing, else make this scan the key (its pose; its lines the map did
        not explain are picked out once a scan off the map needs them)."""
        measured, self._measured = self._measured, None
        if not (self.monitor_params.scan_step and self._tracked()):
            self._key = None
        elif measured is not None:
            self._key.rel, self._key.rel_cov = measured
        else:
            self._key = KeyScan(np.array(pose, float), np.array(P, float), observed,
                                np.zeros(3), np.zeros((3, 3)), self._scan_used)

    def _missed(self, nominal, key, rel, rel_cov):
        """A scan whose lines did not pair with the key scan's: the nominal trial. The key is
        carried over it (its relative pose predicted by the odometry) unless the key missed the
        scan before too or the map corrected this one: one scan that does not pair (a person
        across the corridor, a sharp turn) does not discard the key's anchor, a second in a
        row makes the scan the next key (:meth:`_remember`)."""
        if not key.missed and nominal.n_used == 0:
            key.missed = True
            self._measured = (rel, rel_cov)
        return nominal

    def _scan_step(self, nominal, observed, scan, t, step, monitor, velocity):
        """The pose measured against the key scan's lines, off the map
        (:mod:`lfcs.localization.scan_step`); the nominal trial unless at least two of the
        scan's unexplained lines pair with the key scan's and the map does not reject the
        result."""
        threshold = getattr(self.gate.obj, "threshold", None)
        lines = unexplained(observed, nominal.used)   # the map's own lines correct the pose, once
        if threshold is None or len(lines) < 2:
            return nominal
        key, (pose_prev, _, odom_from, odom_to, dt) = self._key, step
        if key.lines is None:                 # once per key scan
            key.lines = key_lines_map(unexplained(key.observed, key.used), self.offset)
            if len(key.lines) >= 2:
                key.prepared = self.matcher.call("prepare", key.lines)
                key.table = line_table(key.lines.rho, key.lines.alpha, key.lines.covariance)
        if key.prepared is None:
            return nominal
        pred = self._predict(pose_prev, np.zeros((3, 3)), odom_from, odom_to, t, dt)
        R = frame_rotation(float(pose_prev[2]))
        rel, rel_cov = predict_relative(key.rel, key.rel_cov, between(pose_prev, pred[0]),
                                        R.T @ pred[1] @ R)
        oi, mi = self.matcher.call("match", key.prepared, lines, *self._sensor(rel, rel_cov),
                                   t=t)
        if len(oi) < 2:
            return self._missed(nominal, key, rel, rel_cov)
        up = update_indexed(rel, rel_cov, lines.rho, lines.alpha, lines.covariance, oi,
                            key.table, mi, offset=self.offset, threshold=threshold,
                            precise_first=True)
        if np.count_nonzero(up.accepted) < 2:
            return self._missed(nominal, key, rel, rel_cov)
        key.missed = False
        alt = self._trial_at("scan-step", observed, scan, t, *absolute_pose(key, up.x, up.P),
                             monitor, velocity)
        if alt.suspect:
            return nominal
        self.stats.scan_steps += 1
        if alt.n_used == 0:                   # the map corrected nothing: the key carries on
            self._measured = (up.x, up.P)
        return alt
