"""The pipeline's trials of the motion model's other predictions (:mod:`lfcs.localization.realign`).

:class:`Alternatives` is the part of :class:`~lfcs.localization.pipeline.Pipeline` that
tries, on one scan, predictions other than the nominal odometry step: the step with its
translation reversed on every scan whose step translates (:meth:`Alternatives._sign_test`,
the sign-flip hypothesis), and the gross-error alternatives on a suspect scan
(:meth:`Alternatives._realign`).  The choices themselves are pure functions of
:mod:`lfcs.localization.realign`; this mixin only calls the components (the motion model,
the matcher through ``_trial``) and counts.
"""

from __future__ import annotations

from lfcs.localization.realign import realign, sign_check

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

        best = realign(nominal, step[:4], alternatives, trial, self.monitor_params.realign_margin)
        self._fallback = None if best.name in ("nominal", "undo") else (nominal.pose, nominal.P)
        if best is not nominal:
            self.stats.realigned += 1
            if hasattr(self.motion.obj, "gross_error"):    # it may distrust the odometry
                self.motion.call("gross_error", best.name, t=t)
        return best
