"""The localization runner: odometry predicts, matched lines correct.

:class:`Pipeline` consumes a time-ordered stream of
:class:`~lfcs.scans.scan.OdometryEvent` / :class:`~lfcs.scans.scan.ScanEvent` and yields
one :class:`Estimate` per scan, following the paper's scheme (Sec. 5):

1. between scans the pose and covariance are propagated in one step by the
   motion model, from the odometry pose of the previous scan to the odometry
   of this one (the scan's own odometry pose when the log attaches one, else
   the latest odometry message);
2. the scan is filtered, lines are extracted and matched to the map at the
   predicted sensor pose, and every matched line updates the pose at that
   still pose -- one after the other (``"sequential"``, the most precise
   line first: smallest determinant of its covariance) or together
   (``"batch"``) -- each passing the observation gate first;
3. the lost-track monitor judges the scan (NIS, matched lines, coverage of its
   points by the map); a scan it finds suspect tries the motion model's
   gross-error alternatives first (:mod:`lfcs.localization.realign`).

Bad input policy (skip-and-count, :class:`RunStats`; docs/localization.md): an event
older than the previous one is skipped (``skipped_backwards``) or an
:class:`~lfcs.errors.InputError` (``on_time_backwards="error"``); NaN / inf / zero
ranges are invalid beams (``nan_beams`` counts NaN); a scan before any odometry with
no initial pose is skipped (``skipped_no_pose``).

Every call into a plugin component (filters, extractor, matcher, gate,
motion model, and the log reader through :func:`guarded_events`) goes
through :meth:`lfcs.components.Component.call`: an exception other than an
:class:`~lfcs.errors.LfcsError` becomes a :class:`~lfcs.errors.PluginError`
naming the component.
"""

from __future__ import annotations

import math
from typing import Iterable, Iterator

import numpy as np

from lfcs.components import ScanContext, guarded_events, takes_context
from lfcs.errors import InputError, LfcsError, PluginError
from lfcs.features import ObservedLines
from lfcs.linemap import LineMap
from lfcs.localization.ekf import line_table, sensor_pose, update_indexed, update_matched
from lfcs.localization.scan_coverage import FaceField, map_fit
from lfcs.localization.through_walls import see_through
from lfcs.localization.monitor import LostTrackMonitor, MonitorParams
from lfcs.localization.alternatives import Alternatives
from lfcs.localization.realign import Trial, correction
from lfcs.localization.records import Estimate, OdometryTrack, RunStats, scan_detail
from lfcs.noise import PolarNoise
from lfcs.scans.scan import LaserScan, OdometryEvent, ScanEvent

__all__ = ["Estimate", "RunStats", "Pipeline", "guarded_events"]

#: Initial pose covariance when none is given: 0.5 m, 0.5 m, 0.26 rad standard deviations.
DEFAULT_INITIAL_COV = (0.25, 0.25, 0.07)


class Pipeline(Alternatives):
    """A configured localization pipeline over one map.

    Parameters
    ----------
    linemap : LineMap
        The map (already cut at the scanning height if needed).
    components : lfcs.localization.config.Components
        The :class:`~lfcs.components.Component` of each extension point.
    update : {"sequential", "batch"}
    sensor_offset : array_like, shape (3,)
        Laser pose on the robot.
    monitor : MonitorParams, optional
    on_time_backwards : {"skip", "error"}
    initial_cov : array_like, shape (3, 3), optional
        Initial pose covariance (m², m·rad, rad²) when :meth:`run` is given
        none; default ``diag(DEFAULT_INITIAL_COV)``.
    time_offset : float, optional
        Laser-odometry time offset, seconds (``[log] time_offset``): when set,
        odometry is interpolated at each scan's time plus it.
    noise : PolarNoise, optional
        The sensor model handed to components in their
        :class:`~lfcs.components.ScanContext` (default: the paper's).
    source : str, optional
        The log's name for error messages.
    recovery : lfcs.localization.recovery.recover.RecoveryParams, optional
        What to do when the monitor says lost (default: nothing).
    keep_detail : bool
        Attach a :class:`~lfcs.localization.records.ScanDetail` (the filtered
        scan, its lines, the matched pairs, the odometry pose) to every
        :class:`Estimate` (for recordings: ``lfcs run --mcap``); off by default,
        at no cost.
    """

    def __init__(self, linemap: LineMap, components, *, update: str = "sequential",
                 sensor_offset=(0.0, 0.0, 0.0), monitor: MonitorParams | None = None,
                 on_time_backwards: str = "skip", initial_cov=None, noise=None,
                 time_offset: float | None = None, source=None, recovery=None,
                 keep_detail: bool = False):
        self.filters = list(components.filters)
        self.extractor = components.extractor
        self.matcher = components.matcher
        self.gate = components.gate
        self.motion = components.motion
        self.update_mode = update
        self.offset = tuple(float(v) for v in sensor_offset)
        self.monitor_params = monitor or MonitorParams()
        self.on_time_backwards = on_time_backwards
        self.initial_cov = np.diag(DEFAULT_INITIAL_COV) if initial_cov is None \
            else np.array(initial_cov, float)
        self.source = source
        self.linemap = linemap
        self.noise = noise or PolarNoise()
        # which components take a ScanContext (keyword ``context``), decided once
        self._context_filters = [takes_context(f.obj, "apply") for f in self.filters]
        self._context_extractor = takes_context(self.extractor.obj, "extract")
        self._context_matcher = takes_context(self.matcher.obj, "match")
        self._wants_context = (any(self._context_filters) or self._context_extractor
                               or self._context_matcher)
        self.prepared = self.matcher.call("prepare", linemap)
        self._map_rho = np.asarray(linemap.rho, float)
        self._map_alpha = np.asarray(linemap.alpha, float)
        self._map_cov = np.asarray(linemap.covariance, float)
        self._map_table = line_table(self._map_rho, self._map_alpha, self._map_cov)
        self.stats = RunStats()
        self.time_offset = time_offset  # seconds; set: odometry interpolated at scan time + it
        self._uses_dt = bool(getattr(self.motion.obj, "uses_dt", False))
        self._alternatives = (getattr(self.motion.obj, "alternatives", None)
                              if self.monitor_params.realign else None)
        self._field = None          # the map's FaceField, built on first use
        self._fallback = None       # (pose, P) of the nominal trial a realign just replaced
        self.coverage = None        # the last scan's coverage, when computed
        self.recovery_params = recovery
        self.recovery = None        # the Recovery of the current run, if any
        self._gate_override = None
        self.keep_detail = bool(keep_detail)
        self._pairs = None          # (observed index, map index, accepted) when keep_detail
        self._used = None           # observed lines the last update accepted
        self._scan_used = None      # those of the trial the last scan kept
        self._key = None            # the key scan off the map (scan_step.KeyScan)
        self._measured = None       # (rel, rel_cov) this scan measured against it
        self._off_map = False       # the monitor's verdict on the last scan: off the map

    @classmethod
    def from_config(cls, linemap: LineMap, config, registries, *, source=None, log_name=None,
                    keep_detail: bool = False):
        """Build from a :class:`~lfcs.localization.config.PipelineConfig` (``source``: its
        file; ``keep_detail``: see the class)."""
        from lfcs.localization.config import build_components

        comps = build_components(config, registries, source=source)
        s = config.sensor
        return cls(linemap, comps, update=config.ekf.update, sensor_offset=(s.x, s.y, s.theta),
                   monitor=config.monitor, on_time_backwards=config.log.on_time_backwards,
                   initial_cov=config.ekf.covariance(),
                   noise=PolarNoise(sigma_range=s.sigma_range, sigma_bearing=s.sigma_bearing),
                   time_offset=config.log.time_offset, source=log_name,
                   recovery=config.recovery, keep_detail=keep_detail)

    # ----------------------------------------------------------------- running
    def run(self, events: Iterable, initial_pose=None, initial_cov=None,
            stats: RunStats | None = None, global_start: bool = False) -> Iterator[Estimate]:
        """Localize along ``events``; yields one record per processed scan.

        Parameters
        ----------
        events : iterable of OdometryEvent / ScanEvent
        initial_pose : array_like, shape (3,), optional
            Map-frame start pose (default: the first odometry pose of the log).
        initial_cov : array_like, shape (3, 3), optional
            Default: the pipeline's ``initial_cov`` (``[ekf] initial_covariance``).
        stats : RunStats, optional
            Counters to update in place (default: a new one); also :attr:`stats`.
        global_start : bool
            No known start pose: re-localize globally from the map first
            (needs ``recovery``; see :mod:`lfcs.localization.recovery.recover`).
        """
        st = self.stats = RunStats() if stats is None else stats
        monitor = LostTrackMonitor(self.monitor_params)
        pose = None if initial_pose is None else np.array(initial_pose, float).reshape(3)
        P = self.initial_cov.copy() if initial_cov is None else np.array(initial_cov, float)
        odo = OdometryTrack()
        last_t = -math.inf
        if self.time_offset is not None:
            from lfcs.localization.timing import odometry_at_scans

            events = odometry_at_scans(events, self.time_offset)
        recovery = self._start_recovery(global_start)
        self._key = self._measured = None
        for ev in events:
            t = float(ev.t)
            if not self._in_order(t, last_t):
                continue
            last_t = t
            if isinstance(ev, OdometryEvent):
                st.odometry += 1
                odo.observe(t, ev.pose)
                if pose is None:
                    pose, odo.ref = np.array(ev.pose, float), ev.pose
                continue
            if not isinstance(ev, ScanEvent):
                continue
            st.scans += 1
            odom_now = ev.odom_pose if ev.odom_pose is not None else odo.last
            if pose is None:
                if odom_now is None:
                    st.skipped_no_pose += 1
                    continue
                pose, odo.ref = np.array(odom_now, float), odom_now
            pose, P, step = self._advance(pose, P, odo, odom_now, t)
            velocity = odo.velocity() if self.filters else None   # (v, omega): de-skewing
            pose, P, record = self._correct(ev.scan, t, pose, P, velocity, monitor, step)
            if recovery is not None:
                pose, P, record = self._recover(recovery, pose, P, record, odom_now, monitor)
            self._remember(pose, P, self._seen[1])
            if self.keep_detail:
                record = record._replace(detail=scan_detail(*self._seen, self._pairs, odom_now))
            yield record

    def _in_order(self, t: float, last_t: float) -> bool:
        """False for an event to skip (older than the previous); raises under ``"error"``."""
        if t >= last_t:
            return True
        if self.on_time_backwards == "error" or math.isnan(t):
            raise InputError(self.source, f"timestamps go backwards: t={t:.6f} s after "
                                          f"t={last_t:.6f} s")
        self.stats.skipped_backwards += 1
        return False

    # ---------------------------------------------------------------- recovery
    def _start_recovery(self, global_start):
        from lfcs.localization.recovery.recover import start_recovery

        self._gate_override = None
        self.recovery = start_recovery(self.recovery_params, self.linemap, self.offset,
                                       global_start, self.monitor_params)
        if self.recovery is not None:
            self.stats.recovery_events = self.recovery.events
        return self.recovery

    def _recover(self, recovery, pose, P, record, odom, monitor):
        """Let :class:`~lfcs.localization.recovery.recover.Recovery` act on the scan's verdict."""
        recovery.note(monitor.suspect, self._off_map)
        if recovery.mode == "tracking" and not (record.lost or recovery.coasting):
            recovery.tracked(pose, P, odom)          # the common case: nothing to do
            return pose, P, record
        scan, observed = self._seen
        pose, P, lost, reset = recovery.after_scan(pose, P, record.lost, monitor.suspect,
                                                   record.n_used, observed, scan, odom)
        self._gate_override = recovery.gate_threshold
        if reset:
            monitor.reset()
        if lost != record.lost:
            self.stats.lost_scans += int(lost) - int(record.lost)
        record = record._replace(x=float(pose[0]), y=float(pose[1]), theta=float(pose[2]),
                                 cov=P, lost=lost, confirmed=recovery.trust_filter or not lost)
        return pose, P, record

    def _advance(self, pose, P, odo, odom_now, t):
        """Predict to ``odom_now``; ``step``: ``(pose, P, odom_from, odom_to, dt)`` or ``None``."""
        step = None
        if odom_now is not None:
            if odo.ref is not None and odom_now is not odo.ref:
                step = (pose, P, odo.ref, odom_now, 0.0 if odo.ref_t is None else t - odo.ref_t)
                pose, P = self._predict(*step[:4], t, step[4])
            odo.ref, odo.ref_t = odom_now, t
        return pose, P, step

    def _predict(self, pose, P, odom_from, odom_to, t, dt=0.0):
        extra = {"dt": dt} if self._uses_dt else {}  # e.g. the odometry model's floor per second
        new_pose, new_P = self.motion.call("predict", pose, P, odom_from, odom_to, t=t, **extra)
        if not (math.isfinite(new_pose[0]) and math.isfinite(new_pose[1])
                and math.isfinite(new_pose[2])):
            m = self.motion
            raise PluginError(m.plugin, f"{m.kind} {m.name!r} returned a non-finite pose "
                                      f"{tuple(new_pose)} (scan at t={t:.6f} s; odometry "
                                      f"{tuple(odom_from)} -> {tuple(odom_to)})")
        return new_pose, new_P

    def _sensor(self, pose, P):
        """The predicted sensor pose (3,) and its covariance (3, 3)."""
        if self.offset == (0.0, 0.0, 0.0):
            return pose, P
        s_pose, jac = sensor_pose(pose, self.offset)
        return s_pose, jac @ P @ jac.T

    def _context(self, t, sensor, velocity) -> ScanContext | None:
        if not self._wants_context:
            return None
        s_pose, s_cov = sensor
        return ScanContext(t, np.array(s_pose, float), np.array(s_cov, float), self.linemap,
                           self.noise, velocity)

    def _correct(self, scan: LaserScan, t, pose, P, velocity, monitor, step=None):
        """Filter, extract, match, gate, update and judge one scan (``step``: see
        :meth:`_advance`, for the motion model's alternatives, :mod:`~lfcs.localization.realign`)."""
        st = self.stats
        st.nan_beams += int(np.count_nonzero(np.isnan(scan.ranges)))
        sensor = self._sensor(pose, P)  # the predicted sensor pose: for the context and matching
        context = self._context(t, sensor, velocity)
        scan = self._filter(scan, velocity, context, t)
        extra = {"context": context} if self._context_extractor else {}
        observed = self.extractor.call("extract", scan, t=t, **extra)
        if not isinstance(observed, ObservedLines):
            raise PluginError(self.extractor.plugin,
                              f"extractor {self.extractor.name!r} returned "
                              f"{type(observed).__name__}, not ObservedLines")
        self._seen = (scan, observed)
        trial = self._trial("nominal", observed, scan, t, pose, P, monitor, context)
        if step is not None and self.monitor_params.sign_test:
            trial = self._sign_test(trial, observed, scan, t, step, monitor, velocity)
        if step is not None and self._alternatives is not None and monitor.wants_realign(
                trial.suspect, trial.coverage):
            trial = self._realign(trial, observed, scan, t, step, monitor, velocity)
        else:
            self._fallback = None
        self._off_map = trial.suspect is None and monitor.unexplained(
            len(observed), trial.n_match, trial.coverage)
        if step is not None and self._off_map and self._wants_scan_step():
            trial = self._scan_step(trial, observed, scan, t, step, monitor, velocity)
        n_ext = len(observed)
        self._pairs, self._scan_used = trial.pairs, trial.used
        st.extracted += n_ext
        st.matched += trial.n_match
        st.gate_rejected += trial.n_match - trial.n_used
        lost = monitor.record(trial.suspect)
        st.lost_scans += lost
        self.coverage = trial.coverage
        rec = Estimate(t, float(trial.pose[0]), float(trial.pose[1]), float(trial.pose[2]),
                       trial.P, n_ext, trial.n_match, trial.nis, lost, trial.n_used)
        return trial.pose, trial.P, rec

    def _filter(self, scan, velocity, context, t):
        for comp, with_context in zip(self.filters, self._context_filters):
            extra = {"context": context} if with_context else {}
            scan = comp.call("apply", scan, velocity, t=t, **extra)
            if not isinstance(scan, LaserScan):
                raise PluginError(comp.plugin, f"scan filter {comp.name!r} returned "
                                               f"{type(scan).__name__}, not a LaserScan")
        return scan

    def _trial(self, name, observed, scan, t, pose, P, monitor, context=None):
        """Match and update from the prediction ``pose``, ``P``; judged by ``monitor``."""
        sensor, prior = self._sensor(pose, P), (pose, P)
        n_match, n_used, nis = 0, 0, 0.0
        self._pairs = self._used = None     # set by _match_update for this trial only
        if len(observed):
            pose, P, n_match, n_used, nis = self._match_update(observed, t, pose, P, sensor,
                                                               context)
        coverage = through = None           # coverage at the pose itself (no P): comparable
        if monitor.uses_coverage:
            if self._field is None:
                self._field = FaceField.build(self.linemap)   # the map's faces, indexed once
            (s_pose, s_cov), k = self._sensor(pose, P), self.monitor_params.coverage_sigmas
            coverage = map_fit(self._field, scan, s_pose, None, self.noise, k).coverage
            if monitor.wants_see_through(len(observed), n_match, coverage):
                through = see_through(self._field.linemap, scan, s_pose, s_cov, self.noise, k,
                                      **self.monitor_params.see_options)[0]
        suspect = monitor.judge(nis, len(observed), n_match, coverage, through)
        return Trial(name, pose, P, n_match, n_used, nis, coverage, suspect, self._pairs,
                     correction(prior, pose), self._used)

    def _match_update(self, observed, t, pose, P, sensor, context=None):
        s_pose, s_cov = sensor
        extra = {"context": context} if self._context_matcher else {}
        oi, mi = self.matcher.call("match", self.prepared, observed, s_pose, s_cov, t=t, **extra)
        if len(oi) == 0:
            return pose, P, 0, 0, 0.0
        gate = self.gate.obj
        threshold = getattr(gate, "threshold", None)
        if threshold is not None and self._gate_override is not None:   # recovering
            threshold = max(threshold, self._gate_override)
        sequential = self.update_mode == "sequential"
        if threshold is not None and sequential:
            # a chi-square gate: the compiled kernel compares distances directly; the most
            # precise line goes first (smallest det of its covariance) so a short, poorly
            # fitted line cannot pull the estimate before the long ones are in
            up = update_indexed(pose, P, observed.rho, observed.alpha, observed.covariance, oi,
                                self._map_table, mi, offset=self.offset, threshold=threshold,
                                precise_first=True)
        else:
            try:
                oi, mi, up = update_matched(pose, P, observed, oi, mi, self._map_rho,
                                            self._map_alpha, self._map_cov, offset=self.offset,
                                            mode=self.update_mode, threshold=threshold,
                                            accept=gate.accept)
            except LfcsError:
                raise
            except Exception as exc:  # the gate's accept() raised inside the update
                raise self.gate.error(exc, t) from exc
        if self.keep_detail:
            self._pairs = (np.asarray(oi), np.asarray(mi), np.asarray(up.accepted, bool))
        self._used = np.asarray(oi)[np.asarray(up.accepted, bool)]
        n_used = int(np.count_nonzero(up.accepted))
        return up.x, up.P, len(oi), n_used, up.nis


