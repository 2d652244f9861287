"""Lost-track monitor: flags a filter whose innovations stay implausible.

After each scan the pipeline reports the scan's normalized innovation
squared (NIS, the sum of ``nu^T S^-1 nu`` over its matched lines) and how
many lines were extracted and matched.  The scan is **suspect** when

* its NIS exceeds ``chi2_quantile(probability, 2 * n_matched)`` (the
  innovations are too large for the filter's own covariance), or
* at least ``min_extracted`` lines were extracted but none matched
  (``count_unmatched``: the map no longer explains what the laser sees), or
  fewer than ``min_matched_fraction`` of them matched (a filter that latched
  onto a wrong pose explaining one wall keeps a plausible NIS), or
* fewer than ``min_coverage`` of its valid points lie on the map -- within
  ``coverage_sigmas`` standard deviations of a face the sensor faces
  (:mod:`lfcs.localization.scan_coverage`): the lines it matched may fit, but the
  scan as a whole is not explained (an aliased pose).

The last three say the map does not *explain* the scan.  That is suspect only
when the map also *contradicts* it: more than ``max_see_through`` of its beams
pass through mapped walls (:mod:`lfcs.localization.through_walls`).  A scan the
map does not explain whose beams do not cross mapped walls is **off the map**
(the robot drives where the map has no walls, e.g. a map built from part of a
log): it is not judged unless the lines it matched fail the NIS gate; the
filter goes on with odometry and its covariance grows (``off_map = false``:
such scans are suspect, as before).

The track is **lost** once ``consecutive`` scans in a row are suspect, and
stays lost until a scan is not suspect.  Scans with too few extracted lines
neither count nor reset, unless their coverage is known and too small.
"""

from __future__ import annotations

from pydantic import Field

from lfcs.gating import chi2_quantile
from lfcs.models import StrictModel

__all__ = ["MonitorParams", "LostTrackMonitor"]


class MonitorParams(StrictModel):
    """Parameters of the lost-track monitor (``[monitor]`` in the pipeline config)."""

    probability: float = Field(0.999, gt=0, lt=1, description="NIS gate probability")
    consecutive: int = Field(10, ge=1, description="suspect scans in a row that mean lost")
    count_unmatched: bool = Field(True, description="a scan with lines but no match is suspect")
    min_extracted: int = Field(2, ge=1, description="lines needed for a scan to be judged")
    min_matched_fraction: float = Field(
        0.25, ge=0, le=1, allow_inf_nan=False,
        description="a judged scan matching a smaller fraction of its lines is suspect")
    min_coverage: float = Field(
        0.3, ge=0, le=1, allow_inf_nan=False,
        description="a scan with a smaller fraction of its points on the map is suspect (0: off)")
    coverage_sigmas: float = Field(3.0, gt=0, le=10, allow_inf_nan=False,
                                   description="a point within this many std of a face is on it")
    off_map: bool = Field(True, description="a scan with little on the map and few beams "
                          "through mapped walls is off the map (not judged), not suspect")
    max_see_through: float = Field(
        0.1, ge=0, le=1, allow_inf_nan=False,
        description="a scan below min_coverage with a larger fraction of its beams through "
                    "mapped walls is contradicted (suspect); with fewer it is off the map")
    see_through_max_range: float = Field(
        40.0, gt=0, allow_inf_nan=False,
        description="longer beams are no evidence of seeing through a wall, metres (many "
                    "scanners report no return as their maximum range, 81.9 m on a SICK LMS)")
    opening: float = Field(
        1.2, ge=0, allow_inf_nan=False,
        description="beams through one mapped face only, no longer than this, are no "
                    "contradiction: a door mapped closed, open now, metres (a door's width)")
    scan_step: bool = Field(True, description="a scan off the map measures its pose by its "
                            "lines against a key scan's (those the map explained in neither "
                            "left out) instead of trusting odometry alone "
                            "(lfcs.localization.scan_step)")
    realign: bool = Field(True, description="a suspect scan tries the motion model's "
                          "alternative predictions (its gross-error component) and keeps the "
                          "one that explains the scan")
    realign_below: float = Field(
        0.0, ge=0, le=1, allow_inf_nan=False,
        description="a scan the monitor accepts still tries the alternatives when its coverage "
                    "is below this (0: only suspect scans do)")
    sign_test: bool = Field(True, description="every scan whose step translates also tries "
                            "the step with its translation reversed (a driver that lost the "
                            "sign), nominal noise, and keeps the one that explains the scan")
    sign_margin: float = Field(
        0.05, ge=0, le=1, allow_inf_nan=False,
        description="the coverage the reversed step must add to replace the nominal one "
                    "(and a position-widened gross alternative to replace an explained "
                    "heading-only one)")
    sign_evidence: float = Field(
        0.1, ge=0, allow_inf_nan=False,
        description="below realign_margin, the reversed step must also need a correction this "
                    "much smaller (d^T P^-1 d of the update) than the nominal one")
    realign_margin: float = Field(
        0.2, ge=0, le=1, allow_inf_nan=False,
        description="the coverage an alternative must add to replace the nominal prediction")


    @property
    def see_options(self) -> dict:
        """The keywords of :func:`lfcs.localization.through_walls.see_through` these set."""
        return {"max_range": self.see_through_max_range, "opening": self.opening}


class LostTrackMonitor:
    """Counts suspect scans in a row; see the module docstring.

    Parameters
    ----------
    params : MonitorParams
    """

    def __init__(self, params: MonitorParams | None = None):
        self.params = params or MonitorParams()
        self.streak = 0
        self.lost = False
        self.suspect = None             # the last scan's verdict (None: not judged)
        self._gates = {}

    def gate(self, n_matched: int) -> float:
        """NIS bound for a scan with ``n_matched`` lines (2 dof each)."""
        bound = self._gates.get(n_matched)
        if bound is None:
            bound = self._gates[n_matched] = chi2_quantile(self.params.probability, 2 * n_matched)
        return bound

    def judge(self, nis: float, n_extracted: int, n_matched: int,
              coverage: float | None = None, see_through: float | None = None) -> bool | None:
        """The verdict on one scan (``None``: not judged), without counting it.

        ``coverage``: the fraction of its points on the map, when known;
        ``see_through``: the fraction of its beams through mapped walls, when known
        (:meth:`wants_see_through`).  Matched lines failing the NIS gate are suspect; a
        scan the map does not explain (:meth:`unexplained`) is suspect unless it is off the
        map (``see_through`` at most ``max_see_through``: not judged).
        """
        if n_matched > 0 and not nis <= self.gate(n_matched):
            return True
        if self.unexplained(n_extracted, n_matched, coverage):
            off_map = see_through is not None and see_through <= self.params.max_see_through
            return None if off_map else True
        return False if n_matched > 0 else None

    def unexplained(self, n_extracted: int, n_matched: int, coverage: float | None) -> bool:
        """Whether the map fails to explain a scan: coverage below ``min_coverage``, or
        enough lines extracted and fewer than ``min_matched_fraction`` of them matched (none
        matched counts when ``count_unmatched``)."""
        p = self.params
        if coverage is not None and coverage < p.min_coverage:
            return True
        if n_extracted < p.min_extracted:
            return False
        return n_matched < p.min_matched_fraction * n_extracted if n_matched else (
            p.count_unmatched)

    def wants_see_through(self, n_extracted: int, n_matched: int,
                          coverage: float | None) -> bool:
        """Whether a scan is judged by its beams through mapped walls (off the map or not)."""
        return self.params.off_map and self.unexplained(n_extracted, n_matched, coverage)

    def wants_realign(self, suspect: bool | None, coverage: float | None) -> bool:
        """Whether a scan tries the motion model's alternatives: a suspect one, one off the
        map (not judged, coverage below ``min_coverage``), one below ``realign_below``."""
        if suspect or coverage is None:
            return bool(suspect)
        return (suspect is None and self.params.off_map and coverage < self.params.min_coverage
                ) or coverage < self.params.realign_below

    @property
    def uses_coverage(self) -> bool:
        """Whether the verdicts need the scans' coverage."""
        return self.params.min_coverage > 0 or self.params.realign

    def update(self, nis: float, n_extracted: int, n_matched: int,
               coverage: float | None = None) -> bool:
        """Account for one scan; returns whether the track is lost now."""
        return self.record(self.judge(nis, n_extracted, n_matched, coverage))

    def record(self, suspect: bool | None) -> bool:
        """Count one scan's verdict (:meth:`judge`); returns whether the track is lost now."""
        p = self.params
        if suspect is None:
            self.suspect = None
            return self.lost                      # nothing to judge
        self.suspect = suspect
        self.streak = self.streak + 1 if suspect else 0
        self.lost = self.streak >= p.consecutive
        return self.lost

    def reset(self) -> None:
        """Forget the history (e.g. after re-initializing the pose)."""
        self.streak, self.lost, self.suspect = 0, False, None
