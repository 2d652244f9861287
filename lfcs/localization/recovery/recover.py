"""Recovery of a lost track: widen step by step, then re-localize globally.

:class:`Recovery` watches the lost-track monitor's verdict after every scan
(:class:`lfcs.localization.monitor.LostTrackMonitor`) and acts on the filter's state:

1. **tracking**: nothing to do while the monitor is satisfied;
2. **widening**: once lost, the pose covariance is inflated by
   ``diag(sigma_xy^2, sigma_xy^2, sigma_theta^2)`` times the step number
   squared (``k sigma`` at step ``k``) and the observation gate widened to
   ``gate_probability``; each step lasts ``scans_per_step`` scans; the track
   is back once the monitor has accepted ``recovered_scans`` judged scans in
   a row, each using at least ``min_lines`` lines (one plausible line at a
   wrong pose is easy with a wide covariance);
3. **global**: after ``widen_steps`` steps, pose hypotheses come from the map
   (:func:`lfcs.localization.recovery.relocalize.relocalize`), are moved with the
   odometry and scored on each new scan; after ``confirm_scans`` scans the
   best is accepted when its mean score reaches ``min_score`` and beats the
   next distinct hypothesis by ``margin`` and the scans pinned it in every
   direction: the points on the map at it, summed over the scans, face its
   weakest direction with at least ``min_constraint`` metres of wall
   (:mod:`lfcs.localization.scan_coverage`; a corridor's axis has none) -- until
   then it keeps being scored on new scans (up to ``max_confirm_scans``,
   then new hypotheses are drawn) -- and the filter restarts there with
   ``relocalized_sigma_*`` -- otherwise new hypotheses are drawn.  The
   tracked pose is scored on the same scans: while it reaches ``min_score``
   a hypothesis must beat it by ``track_margin`` (a corridor that repeats
   further on must not make the robot jump), else the track is kept.  The
   filter keeps running meanwhile (its pose is reported, flagged lost); if
   the monitor accepts ``recovered_scans`` scans in a row first, the search
   is dropped.  Once a track was tracked, a jump beyond its uncertainty
   needs it contradicted: while the scans leave the tracked pose
   uncontradicted only hypotheses within its covariance (position,
   chi-square 0.999) may be accepted, and a hypothesis beyond the
   odometry's reach from where the track was last tracked (``reach_factor``
   times the path driven since, :mod:`lfcs.localization.recovery.reach`) needs
   ``track_margin``'s lead over the next one instead of ``margin``'s: a
   look-alike 20 m away after 5 m of driving is not taken on a 0.05 lead.

Before 2 and 3, **coasting**: a lost verdict on a scan that does not
contradict the pose -- at most the monitor's ``max_see_through`` of its
beams through mapped walls (:func:`lfcs.localization.through_walls.see_through`,
with the filter's covariance) -- while the position std stays within
``coast_sigma_xy`` keeps the track (the map is silent there, e.g. a map of
half a log); the row is tracked and a ``coasting`` event marks the span.

``lfcs run --global`` starts in the global state, with no initial pose:
then the filter's own pose counts for nothing until a hypothesis is
confirmed.  Pure numerics: poses and covariances in and out; metres,
radians.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from lfcs.gating import chi2_quantile
from lfcs.localization.scan_coverage import FaceField, map_fit, weakest_direction
from lfcs.localization.ekf import sensor_pose
from lfcs.localization.motion.diffdrive import apply_motion, relative_motion
from lfcs.localization.through_walls import see_through
from lfcs.localization.recovery.reach import OdometricReach
from lfcs.localization.recovery.relocalize import (MapScorer, RelocalizeParams, neighbour_pairs,
                                                   relocalize)
from lfcs.localization.se2 import invert
from lfcs.models import StrictModel

__all__ = ["RecoveryParams", "Recovery", "start_recovery"]


class RecoveryParams(StrictModel):
    """Parameters of lost-track recovery (``[recovery]`` in the pipeline config)."""

    enabled: bool = Field(True, description="act on the monitor's lost flag")
    widen_steps: int = Field(2, ge=0, description="covariance inflation steps before "
                             "global re-localization")
    scans_per_step: int = Field(8, ge=1, description="scans each inflation step lasts")
    sigma_xy: float = Field(0.3, ge=0, description="position std added per step, metres")
    sigma_theta_deg: float = Field(10.0, ge=0, description="heading std added per step, degrees")
    recovered_scans: int = Field(5, ge=1, description="judged scans in a row the monitor "
                                 "must accept to end a recovery")
    min_lines: int = Field(2, ge=1, description="lines a scan must use to count as accepted")
    gate_probability: float = Field(0.9999, gt=0, lt=1,
                                    description="observation gate while recovering (2 dof)")
    relocalize: bool = Field(True, description="global re-localization after the steps")
    confirm_scans: int = Field(5, ge=1, description="scans scoring the hypotheses")
    min_score: float = Field(0.6, gt=0, le=1, description="mean fraction of scan points on "
                             "map faces a confirmed hypothesis needs")
    margin: float = Field(0.05, ge=0, description="its lead over the next distinct hypothesis")
    reach_factor: float = Field(
        2.0, ge=0, allow_inf_nan=False,
        description="a hypothesis farther from where the track was last tracked than this "
        "times the odometry's path since, plus 3 std of that pose, is beyond the odometry's "
        "reach (a kidnap or a look-alike) and needs track_margin's lead, not margin's "
        "(lfcs.localization.recovery.reach)")
    min_constraint: float = Field(1.0, ge=0, description="wall length (metres, summed over "
                                  "the confirmation scans) facing a hypothesis' weakest "
                                  "direction before it is accepted: none along a corridor")
    max_confirm_scans: int = Field(40, ge=1, description="scans a hypothesis waits for its "
                                   "weakest direction to be constrained before new ones "
                                   "are drawn")
    track_margin: float = Field(0.2, ge=0, le=1, description="its lead over the tracked pose "
                                "when the track still explains the scans (min_score reached): "
                                "a repetitive building must not make the robot jump")
    local_first: bool = Field(True, description="once tracked, a hypothesis beyond the "
                              "track's uncertainty is accepted only when the scans contradict "
                              "the track (a robot where the map is silent is not moved to a "
                              "look-alike); false: any hypothesis")
    coast_sigma_xy: float = Field(
        0.6, gt=0, allow_inf_nan=False,
        description="largest position std (metres, the pose covariance's major axis) a "
        "coasting track may reach: beyond it the odometry no longer says where the robot "
        "is and the track is lost (default: the widening's reach, widen_steps x sigma_xy)")
    relocalized_sigma_xy: float = Field(0.1, gt=0, description="position std after "
                                        "re-localization, metres")
    relocalized_sigma_theta_deg: float = Field(3.0, gt=0, description="heading std, degrees")
    search: RelocalizeParams = Field(default_factory=RelocalizeParams,
                                     description="hypothesis generation and scoring")


class Recovery:
    """The recovery state machine of one run (see the module docstring).

    Parameters
    ----------
    params : RecoveryParams
    linemap : LineMap
    offset : tuple of float
        Laser pose on the robot (hypotheses are sensor poses).
    """

    def __init__(self, params: RecoveryParams, linemap, offset=(0.0, 0.0, 0.0),
                 max_see_through: float | None = 0.1, see_options: dict | None = None):
        self.params = params
        self.max_see_through = max_see_through   # the monitor's; None: no coasting
        self.see_options = dict(see_options or {})   # see_through's max_range, opening
        self.linemap = linemap.select(~np.asarray(linemap.transparent))   # what a laser sees
        self.offset = tuple(float(v) for v in offset)
        self._to_robot = tuple(float(v) for v in invert(self.offset))
        self._scorer = None
        self._field = None
        # global search needs two opaque faces to pair (and to score against)
        self.can_search = len(self.linemap) >= 2
        self.gate_threshold = None      # a widened gate while recovering, else None
        self.events = []                # (kind, detail) of every transition, for reports
        self._reset("tracking")
        self.trust_filter = True
        self.reach = OdometricReach(params.reach_factor)
        self.coasting = False
        self.left_map = False           # the track drove where the map is silent, then lost it

    def _reset(self, mode):
        self.mode, self.step, self.count, self.good = mode, 0, 0, 0
        self.hyps, self.total, self.seen = np.zeros((0, 3)), np.zeros(0), 0
        self.constraint = np.zeros((0, 2, 2))   # metres of wall, per hypothesis
        self.filter_total = 0.0         # the filter's own pose, scored like the hypotheses
        self.filter_through = 0.0       # and its see-through fractions, summed
        self.last_odom = None
        self.gate_threshold = (None if mode == "tracking"
                               else chi2_quantile(self.params.gate_probability, 2))

    def start_global(self) -> None:
        """Search the whole map from the next scan on (``lfcs run --global``)."""
        self._reset("global")
        self.trust_filter = False

    @property
    def scorer(self) -> MapScorer:
        """The map's scoring grid, built on first use (with the map's line pairs)."""
        if self._scorer is None:
            s = self.params.search
            self._scorer = MapScorer.build(self.linemap, s.resolution, s.hit_distance)
            self._pairs = neighbour_pairs(self.linemap, s.max_pair_distance)
        return self._scorer

    @property
    def field(self) -> FaceField:
        """The map's faces indexed for :func:`~lfcs.localization.scan_coverage.map_fit`."""
        if self._field is None:
            self._field = FaceField.build(self.linemap)
        return self._field

    def note(self, suspect, off_map: bool) -> None:
        """While tracking, the monitor's verdict on a scan: ``off_map`` (the map silent there)
        marks the track as having left the map, an explained scan (``suspect`` false) as on it.
        A track lost after it left the map jumps only within its uncertainty
        (:meth:`_reachable`): its pose is off by what odometry gathered there, not kidnapped."""
        if self.mode == "tracking":
            self.left_map = bool(off_map) or (self.left_map and suspect is not False)

    def tracked(self, pose, P, odom) -> None:
        """A scan the track kept (no verdict for the recovery to act on): where it was, for
        the reach of a later jump (:class:`~lfcs.localization.recovery.reach.OdometricReach`)."""
        if self.mode == "tracking" and self.trust_filter:
            self.reach.anchor(pose, P, odom)

    def after_scan(self, pose, P, lost, suspect, n_used, observed, scan, odom):
        """Account for one scan; returns ``(pose, P, lost, reset_monitor)``.

        Parameters
        ----------
        pose : ndarray, shape (3,)
            The filter's robot pose after the scan.
        P : ndarray, shape (3, 3)
        lost : bool
            The monitor's verdict on the track.
        suspect : bool or None
            Its verdict on this scan (``None``: not judged).
        n_used : int
            Lines that updated the pose on this scan.
        observed : ObservedLines
            The scan's lines, sensor frame.
        scan : LaserScan
            The (filtered) scan: its valid points score the hypotheses.
        odom : array_like, shape (3,) or None
            Odometry pose of the scan.
        """
        if not self.params.enabled:
            return pose, P, lost, False
        coast = self.mode == "tracking" and lost and self._may_coast(pose, P, scan)
        if self.mode == "tracking" and (coast or not lost):
            self.tracked(pose, P, odom)
        else:
            self.reach.drive(odom)
        if self.mode == "tracking":
            if not lost:
                self.coasting = False
                return pose, P, lost, False
            if coast:
                return self._coast(pose, P)
        elif self.mode != "global" or self.trust_filter:
            accepted = suspect is False and n_used >= self.params.min_lines
            self.good = 0 if suspect else self.good + accepted
            if self.good >= self.params.recovered_scans:
                self.events.append(("recovered", self.mode))
                self._reset("tracking")
                return pose, P, False, False
        if self.mode == "tracking":
            self._reset("widening")
            self.events.append(("lost", "widening"))
        if self.mode == "widening":
            return self._widen(pose, P)
        return self._search(pose, P, observed, scan, odom)

    @property
    def _see_limit(self) -> float:
        return 1.0 if self.max_see_through is None else self.max_see_through

    def _seen_through(self, pose, P, scan):
        """The fraction of the scan's beams through mapped walls at ``pose``
        (:func:`lfcs.localization.through_walls.see_through` with the monitor's options;
        ``-1`` without a scan or without ``max_see_through``: nothing to judge)."""
        if scan is None or self.max_see_through is None:
            return -1.0
        s_pose, jac = sensor_pose(pose, self.offset)
        return see_through(self.linemap, scan, s_pose, jac @ P @ jac.T,
                           **self.see_options).fraction

    def _may_coast(self, pose, P, scan) -> bool:
        """A lost verdict the scan does not back: no contradiction, and the position still
        known to ``coast_sigma_xy`` (the covariance's major axis)."""
        sd = math.sqrt(max(float(np.linalg.eigvalsh(np.asarray(P, float)[:2, :2])[-1]), 0.0))
        return (sd <= self.params.coast_sigma_xy
                and 0.0 <= self._seen_through(pose, P, scan) <= self._see_limit)

    def _coast(self, pose, P):
        """A lost verdict the scan does not back (the map is silent, not contradicting):
        the filter goes on from odometry and what matched; the row is tracked."""
        if not self.coasting:
            self.events.append(("coasting", "the map does not explain the scans but no "
                                            "beam contradicts the pose"))
        self.coasting = True
        return pose, P, False, False

    def _widen(self, pose, P):
        p = self.params
        self.count -= 1
        if self.count > 0:
            return pose, P, True, False
        self.step += 1
        if self.step > p.widen_steps:
            if p.relocalize and self.can_search:
                self._reset("global")
                self.events.append(("lost", "global"))
                return pose, P, True, False
            self.step = max(p.widen_steps, 1)
        self.count = p.scans_per_step
        k = self.step
        sig_t = math.radians(p.sigma_theta_deg)
        P = P + np.diag([(k * p.sigma_xy) ** 2, (k * p.sigma_xy) ** 2, (k * sig_t) ** 2])
        return pose, P, True, False

    def _search(self, pose, P, observed, scan, odom):
        p = self.params
        points = scan.points()
        if odom is not None and self.last_odom is not None and len(self.hyps):
            motion = relative_motion(self.last_odom, odom)
            self.hyps = np.array([apply_motion(h, motion) for h in self.hyps])
        self.last_odom = None if odom is None else np.array(odom, float)
        if not self.can_search:
            return pose, P, True, False
        if len(self.hyps) == 0:
            sensor, _ = relocalize(observed, points, self.linemap, self.scorer, p.search,
                                   self._pairs)
            self.hyps = np.array([sensor_pose(s, self._to_robot)[0] for s in sensor]).reshape(-1, 3)
            self.total, self.seen, self.filter_total = np.zeros(len(self.hyps)), 0, 0.0
            self.filter_through = 0.0
            self.constraint = np.zeros((len(self.hyps), 2, 2))
            return pose, P, True, False
        self._score(pose, P, scan, points)
        if self.seen < p.confirm_scans:
            return pose, P, True, False
        return self._decide(pose, P)

    def _score(self, pose, P, scan, points) -> None:
        """Score the hypotheses (and the track) on one more scan."""
        sensors = np.array([sensor_pose(h, self.offset)[0] for h in self.hyps])
        self.total = self.total + self.scorer.score(points, sensors)
        self.constraint = self.constraint + np.array(
            [map_fit(self.field, scan, s).constraint for s in sensors]).reshape(-1, 2, 2)
        if self.trust_filter:  # the track competes too: a jump must explain the scans better
            own = np.array([sensor_pose(pose, self.offset)[0]])
            self.filter_total += float(self.scorer.score(points, own)[0])
            self.filter_through += max(self._seen_through(pose, P, scan), 0.0)
        self.seen += 1

    def _reachable(self, pose, P) -> np.ndarray:
        """Which hypotheses (H,) the track allows: all, unless the scans leave the tracked pose
        uncontradicted (it lost only the map: a wing the map lacks) or the track left the map
        before it was lost (:meth:`note`) -- then only those within its uncertainty
        (position, chi-square 0.999): a jump needs a track contradicted on the map."""
        if (not self.trust_filter or self.max_see_through is None or not self.params.local_first
                or (not self.left_map
                    and self.filter_through / self.seen > self.max_see_through)):
            return np.ones(len(self.hyps), bool)
        d = self.hyps[:, :2] - np.asarray(pose, float)[:2]
        S = np.asarray(P, float)[:2, :2]
        m2 = np.einsum("ni,ij,nj->n", d, np.linalg.pinv(S), d)
        return m2 <= chi2_quantile(0.999, 2)

    def _decide(self, pose, P):
        """Accept the best hypothesis, keep the track, wait, or draw new hypotheses."""
        p = self.params
        mean = np.where(self._reachable(pose, P), self.total / self.seen, 0.0)
        order = np.argsort(-mean, kind="stable")
        best = order[0]
        second = mean[order[1]] if len(order) > 1 else 0.0
        own = self.filter_total / self.seen
        if self.trust_filter and own >= p.min_score and mean[best] - own < p.track_margin:
            self.events.append(("recovered", "the track explains the scans as well as any "
                                             "hypothesis"))
            self._reset("tracking")
            return pose, P, False, True
        lead = p.margin if self.reach.within(self.hyps[best:best + 1, :2])[0] else p.track_margin
        if mean[best] >= p.min_score and mean[best] - second >= lead:
            if weakest_direction(self.constraint[best])[0] < p.min_constraint:
                if self.seen >= p.max_confirm_scans:   # ambiguous along one direction: wait
                    self.hyps = np.zeros((0, 3))
                return pose, P, True, False
            new_pose = self.hyps[best].copy()
            st = math.radians(p.relocalized_sigma_theta_deg)
            new_P = np.diag([p.relocalized_sigma_xy ** 2, p.relocalized_sigma_xy ** 2, st ** 2])
            self.events.append(("relocalized", f"score {mean[best]:.2f} vs {second:.2f}"))
            self._reset("tracking")
            self.trust_filter = True
            return new_pose, new_P, False, True
        self.hyps = np.zeros((0, 3))                  # ambiguous or poor: draw again
        return pose, P, True, False


def start_recovery(params: RecoveryParams | None, linemap, offset, global_start: bool,
                   monitor=None):
    """The :class:`Recovery` of a run (``None`` when disabled); ``global_start`` enables it
    and starts in the global search; ``monitor``: the run's
    :class:`~lfcs.localization.monitor.MonitorParams` (its ``max_see_through``; none when
    its ``off_map`` is off: no coasting either; default: the defaults')."""
    from lfcs.localization.monitor import MonitorParams

    monitor = monitor or MonitorParams()
    max_see_through = monitor.max_see_through if monitor.off_map else None
    if global_start and (params is None or not params.enabled):
        params = (params or RecoveryParams()).model_copy(update={"enabled": True})
    recovery = None if params is None or not params.enabled else Recovery(
        params, linemap, offset, max_see_through, monitor.see_options)
    if global_start:
        recovery.start_global()
    return recovery
