"""The localization runner: odometry predicts, matched lines correct.

:class:`Pipeline` consumes a time-ordered stream of
:class:`~lfcs.scan.OdometryEvent` / :class:`~lfcs.scan.ScanEvent` and yields
one :class:`ScanRecord` per scan, following the paper's scheme (Sec. 5):

1. between scans the pose and covariance are propagated in one step by the
   motion model, from the odometry pose of the previous scan to the odometry
   of this one (the scan's own odometry pose when the log attaches one, else
   the latest odometry message);
2. the scan is filtered, lines are extracted and matched to the map at the
   predicted sensor pose, and every matched line updates the pose at that
   still pose -- one after the other (``"sequential"``, the most precise
   line first: smallest determinant of its covariance) or together
   (``"batch"``) -- each passing the observation gate first;
3. the lost-track monitor judges the scan's NIS.

Bad input policy (documented skip-and-count, see :class:`RunStats`):

* an event older than the previous one is skipped and counted
  (``skipped_backwards``), or raises :class:`~lfcs.errors.InputError` with
  ``on_time_backwards="error"``;
* NaN / inf / zero ranges are invalid beams: counted (``nan_beams`` for
  NaN) and ignored by the extractor; a scan with no valid beam is kept (no
  update);
* a scan before any odometry with no initial pose is skipped and counted
  (``skipped_no_pose``).

Every call into a plugin component (filters, extractor, matcher, gate,
motion model, and the log reader through :func:`guarded_events`) is wrapped:
an exception other than an :class:`~lfcs.errors.LfcsError` becomes a
:class:`~lfcs.errors.PluginError` naming the component.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Iterator, NamedTuple

import numpy as np

from .ekf import line_table, sensor_pose, update_indexed, update_lines
from .errors import InputError, LfcsError, PluginError
from .features import ObservedLines
from .geometry import angle_diff
from .linemap import LineMap
from .monitor import LostTrackMonitor, MonitorParams
from .scan import LaserScan, OdometryEvent, ScanEvent

__all__ = ["ScanRecord", "RunStats", "Pipeline", "guarded_events"]


class ScanRecord(NamedTuple):
    """The filter's state after one scan.

    Attributes
    ----------
    t : float
        Scan time, seconds.
    x, y, theta : float
        Robot pose in the map, metres and radians.
    cov : ndarray, shape (3, 3)
        Pose covariance.
    n_extracted : int
        Lines extracted from the scan.
    n_matched : int
        Lines associated with a map line by the matcher.
    nis : float
        Normalized innovation squared of the matched lines (``2 n_matched`` dof).
    lost : bool
        The lost-track monitor's flag.
    n_used : int
        Matched lines the gate accepted (those that corrected the pose).
    """

    t: float
    x: float
    y: float
    theta: float
    cov: np.ndarray
    n_extracted: int
    n_matched: int
    nis: float
    lost: bool
    n_used: int = 0


@dataclass
class RunStats:
    """Counters of a run (what was read, skipped and matched)."""

    scans: int = 0
    odometry: int = 0
    skipped_backwards: int = 0
    skipped_no_pose: int = 0
    nan_beams: int = 0
    extracted: int = 0
    matched: int = 0
    gate_rejected: int = 0
    lost_scans: int = 0

    @property
    def mean_matched(self) -> float:
        """Mean matched lines per processed scan."""
        done = self.scans - self.skipped_no_pose
        return self.matched / done if done > 0 else 0.0


def _plugin_error(component, exc, t) -> PluginError:
    plugin, name, kind = component
    return PluginError(plugin, f"{kind} {name!r} raised {type(exc).__name__}: {exc} "
                               f"(scan at t={t:.6f} s)")


def guarded_events(events: Iterable, reader: tuple) -> Iterator:
    """Iterate a log reader's events; its crashes become :class:`PluginError`.

    ``reader`` is ``(plugin, name)``; :class:`~lfcs.errors.LfcsError` (e.g. an
    InputError naming a truncated line) passes through unchanged.
    """
    it = iter(events)
    plugin, name = reader
    while True:
        try:
            event = next(it)
        except StopIteration:
            return
        except LfcsError:
            raise
        except Exception as exc:
            raise PluginError(plugin, f"log reader {name!r} raised {type(exc).__name__}: {exc}") from exc
        yield event


class Pipeline:
    """A configured localization pipeline over one map.

    Parameters
    ----------
    linemap : LineMap
        The map (already cut at the scanning height if needed).
    components : lfcs.config.Components
        ``(plugin, name, component)`` triples.
    update : {"sequential", "batch"}
    sensor_offset : array_like, shape (3,)
        Laser pose on the robot.
    monitor : MonitorParams, optional
    on_time_backwards : {"skip", "error"}
    source : str, optional
        The log's name for error messages.
    recovery : lfcs.localization.recovery.RecoveryParams, optional
        What to do when the monitor says lost (default: nothing).
    """

    def __init__(self, linemap: LineMap, components, *, update: str = "sequential",
                 sensor_offset=(0.0, 0.0, 0.0), monitor: MonitorParams | None = None,
                 on_time_backwards: str = "skip", source=None, recovery=None):
        self.filters = [(p, n, "scan filter", c) for p, n, c in components.filters]
        self.extractor = (*components.extractor[:2], "extractor", components.extractor[2])
        self.matcher = (*components.matcher[:2], "matcher", components.matcher[2])
        self.gate = (*components.gate[:2], "gate", components.gate[2])
        self.motion = (*components.motion[:2], "motion model", components.motion[2])
        self.update_mode = update
        self.offset = tuple(float(v) for v in sensor_offset)
        self.monitor_params = monitor or MonitorParams()
        self.on_time_backwards = on_time_backwards
        self.source = source
        self.linemap = linemap
        try:
            self.prepared = self.matcher[3].prepare(linemap)
        except LfcsError:
            raise
        except Exception as exc:
            raise _plugin_error(self.matcher[:3], exc, math.nan) from exc
        self._map_rho = np.asarray(linemap.rho, float)
        self._map_alpha = np.asarray(linemap.alpha, float)
        self._map_cov = np.asarray(linemap.covariance, float)
        self._map_table = line_table(self._map_rho, self._map_alpha, self._map_cov)
        self.stats = RunStats()
        self.recovery_params = recovery
        self.recovery = None        # the Recovery of the current run, if any
        self._gate_override = None

    @classmethod
    def from_config(cls, linemap: LineMap, config, registries, *, source=None, log_name=None):
        """Build from a :class:`~lfcs.config.PipelineConfig` (``source``: the config file)."""
        from .config import build_components

        comps = build_components(config, registries, source=source)
        s = config.sensor
        return cls(linemap, comps, update=config.ekf.update, sensor_offset=(s.x, s.y, s.theta),
                   monitor=config.monitor, on_time_backwards=config.log.on_time_backwards,
                   source=log_name, recovery=config.recovery)

    # ----------------------------------------------------------------- running
    def run(self, events: Iterable, initial_pose=None, initial_cov=None,
            global_start: bool = False) -> Iterator[ScanRecord]:
        """Localize along ``events``; yields one record per processed scan.

        Parameters
        ----------
        events : iterable of OdometryEvent / ScanEvent
        initial_pose : array_like, shape (3,), optional
            Map-frame start pose (default: the first odometry pose of the log).
        initial_cov : array_like, shape (3, 3), optional
            Default ``diag(0.25, 0.25, 0.07)``.
        global_start : bool
            No known start pose: re-localize globally from the map first
            (needs ``recovery``; see :mod:`lfcs.localization.recovery`).
        """
        st = self.stats = RunStats()
        monitor = LostTrackMonitor(self.monitor_params)
        pose = None if initial_pose is None else np.array(initial_pose, float).reshape(3)
        P = np.diag([0.25, 0.25, 0.07]) if initial_cov is None else np.array(initial_cov, float)
        odom_ref = None         # odometry pose the estimate was last propagated to
        last_odom = None        # latest odometry pose
        last_odom_t = None
        prev = None             # (t, pose) of the odometry message before the latest
        last_t = -math.inf
        recovery = self._start_recovery(global_start)
        for ev in events:
            t = float(ev.t)
            if not t >= last_t:
                if self.on_time_backwards == "error" or math.isnan(t):
                    raise InputError(self.source, f"timestamps go backwards: t={t:.6f} s after "
                                                  f"t={last_t:.6f} s")
                st.skipped_backwards += 1
                continue
            last_t = t
            if isinstance(ev, OdometryEvent):
                st.odometry += 1
                if last_odom is not None and t > last_odom_t:
                    prev = (last_odom_t, last_odom)
                last_odom, last_odom_t = ev.pose, t
                if pose is None:
                    pose, odom_ref = np.array(ev.pose, float), ev.pose
                continue
            if not isinstance(ev, ScanEvent):
                continue
            st.scans += 1
            odom_now = ev.odom_pose if ev.odom_pose is not None else last_odom
            if pose is None:
                if odom_now is None:
                    st.skipped_no_pose += 1
                    continue
                pose, odom_ref = np.array(odom_now, float), odom_now
            if odom_now is not None:
                if odom_ref is not None and odom_now is not odom_ref:
                    pose, P = self._predict(pose, P, odom_ref, odom_now, t)
                odom_ref = odom_now
            # (v, omega) for de-skewing, from the last two odometry messages
            velocity = (_velocity(prev, last_odom_t, last_odom)
                        if self.filters and prev is not None else None)
            pose, P, record = self._correct(ev.scan, t, pose, P, velocity, monitor)
            if recovery is not None:
                pose, P, record = self._recover(recovery, pose, P, record, odom_now, monitor)
            yield record

    # ---------------------------------------------------------------- recovery
    def _start_recovery(self, global_start):
        from lfcs.localization.recovery import Recovery, RecoveryParams

        params = self.recovery_params
        self._gate_override = None
        if global_start and (params is None or not params.enabled):
            params = (params or RecoveryParams()).model_copy(update={"enabled": True})
        self.recovery = None if params is None or not params.enabled else Recovery(
            params, self.linemap, self.offset)
        if global_start:
            self.recovery.start_global()
        return self.recovery

    def _recover(self, recovery, pose, P, record, odom, monitor):
        """Let :class:`~lfcs.localization.recovery.Recovery` act on the scan's verdict."""
        if recovery.mode == "tracking" and not record.lost:
            return pose, P, record                   # the common case: nothing to do
        scan, observed = self._seen
        pose, P, lost, reset = recovery.after_scan(pose, P, record.lost, monitor.suspect,
                                                   record.n_used, observed, scan, odom)
        self._gate_override = recovery.gate_threshold
        if reset:
            monitor.reset()
        if lost != record.lost:
            self.stats.lost_scans += int(lost) - int(record.lost)
        record = record._replace(x=float(pose[0]), y=float(pose[1]), theta=float(pose[2]),
                                 cov=P, lost=lost)
        return pose, P, record

    def _predict(self, pose, P, odom_from, odom_to, t):
        try:
            new_pose, new_P = self.motion[3].predict(pose, P, odom_from, odom_to)
        except LfcsError:
            raise
        except Exception as exc:
            raise _plugin_error(self.motion[:3], exc, t) from exc
        if not (math.isfinite(new_pose[0]) and math.isfinite(new_pose[1])
                and math.isfinite(new_pose[2])):
            plugin, name, kind = self.motion[:3]
            raise PluginError(plugin, f"{kind} {name!r} returned a non-finite pose "
                                      f"{tuple(new_pose)} (scan at t={t:.6f} s; odometry "
                                      f"{tuple(odom_from)} -> {tuple(odom_to)})")
        return new_pose, new_P

    def _correct(self, scan: LaserScan, t, pose, P, velocity, monitor):
        """Filter, extract, match, gate and update for one scan."""
        st = self.stats
        st.nan_beams += int(np.count_nonzero(np.isnan(scan.ranges)))
        for comp in self.filters:
            try:
                scan = comp[3].apply(scan, velocity)
            except LfcsError:
                raise
            except Exception as exc:
                raise _plugin_error(comp[:3], exc, t) from exc
            if not isinstance(scan, LaserScan):
                raise PluginError(comp[0], f"scan filter {comp[1]!r} returned "
                                           f"{type(scan).__name__}, not a LaserScan")
        try:
            observed = self.extractor[3].extract(scan)
        except LfcsError:
            raise
        except Exception as exc:
            raise _plugin_error(self.extractor[:3], exc, t) from exc
        if not isinstance(observed, ObservedLines):
            raise PluginError(self.extractor[0], f"extractor {self.extractor[1]!r} returned "
                                                 f"{type(observed).__name__}, not ObservedLines")
        self._seen = (scan, observed)
        n_ext = len(observed)
        n_match = n_used = 0
        nis = 0.0
        if n_ext:
            pose, P, n_match, n_used, nis = self._match_update(observed, t, pose, P)
        st.extracted += n_ext
        st.matched += n_match
        st.gate_rejected += n_match - n_used
        lost = monitor.update(nis, n_ext, n_match)
        st.lost_scans += lost
        rec = ScanRecord(t, float(pose[0]), float(pose[1]), float(pose[2]), P, n_ext, n_match,
                         nis, lost, n_used)
        return pose, P, rec

    def _match_update(self, observed, t, pose, P):
        if self.offset == (0.0, 0.0, 0.0):
            s_pose, s_cov = pose, P
        else:
            s_pose, jac = sensor_pose(pose, self.offset)
            s_cov = jac @ P @ jac.T
        try:
            oi, mi = self.matcher[3].match(self.prepared, observed, s_pose, s_cov)
        except LfcsError:
            raise
        except Exception as exc:
            raise _plugin_error(self.matcher[:3], exc, t) from exc
        if len(oi) == 0:
            return pose, P, 0, 0, 0.0
        gate = self.gate[3]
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
            if sequential and len(oi) > 1:          # same order for any other gate
                C = observed.covariance[oi]
                order = np.argsort(C[:, 0, 0] * C[:, 1, 1] - C[:, 0, 1] ** 2, kind="stable")
                oi, mi = oi[order], mi[order]
            z = np.stack([observed.rho[oi], observed.alpha[oi]], axis=1)
            args = (pose, P, z, observed.covariance[oi], self._map_rho[mi],
                    self._map_alpha[mi], self._map_cov[mi])
            try:
                up = update_lines(*args, offset=self.offset, mode=self.update_mode,
                                  threshold=math.inf if threshold is None else float(threshold),
                                  accept=None if threshold is not None else gate.accept)
            except LfcsError:
                raise
            except Exception as exc:
                raise _plugin_error(self.gate[:3], exc, t) from exc
        n_used = int(np.count_nonzero(up.accepted))
        return up.x, up.P, len(oi), n_used, up.nis


def _velocity(prev, t, pose):
    """``(v, omega)`` (m/s, rad/s) between the previous odometry message and this one."""
    t0, p0 = prev
    dt = t - t0
    c, s = math.cos(p0[2]), math.sin(p0[2])
    v = ((pose[0] - p0[0]) * c + (pose[1] - p0[1]) * s) / dt      # signed: reversing < 0
    dth = angle_diff(pose[2], p0[2])
    return (v, dth / dt)
