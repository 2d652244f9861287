"""Lost-track monitor: flags a filter whose innovations stay implausible.

After each scan the pipeline reports the scan's normalized innovation
squared (NIS, the sum of ``nu^T S^-1 nu`` over its matched lines) and how
many lines were extracted and matched.  The scan is **suspect** when

* its NIS exceeds ``chi2_quantile(probability, 2 * n_matched)`` (the
  innovations are too large for the filter's own covariance), or
* at least ``min_extracted`` lines were extracted but none matched
  (``count_unmatched``: the map no longer explains what the laser sees), or
  fewer than ``min_matched_fraction`` of them matched (a filter that latched
  onto a wrong pose explaining one wall keeps a plausible NIS).

The track is **lost** once ``consecutive`` scans in a row are suspect, and
stays lost until a scan is not suspect.  Scans with too few extracted lines
neither count nor reset.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from lfcs.gating import chi2_quantile

__all__ = ["MonitorParams", "LostTrackMonitor"]


class MonitorParams(BaseModel):
    """Parameters of the lost-track monitor (``[monitor]`` in the pipeline config)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    probability: float = Field(0.999, gt=0, lt=1, description="NIS gate probability")
    consecutive: int = Field(10, ge=1, description="suspect scans in a row that mean lost")
    count_unmatched: bool = Field(True, description="a scan with lines but no match is suspect")
    min_extracted: int = Field(2, ge=1, description="lines needed for a scan to be judged")
    min_matched_fraction: float = Field(
        0.25, ge=0, le=1, allow_inf_nan=False,
        description="a judged scan matching a smaller fraction of its lines is suspect")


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

    def update(self, nis: float, n_extracted: int, n_matched: int) -> bool:
        """Account for one scan; returns whether the track is lost now."""
        p = self.params
        if n_matched > 0:
            suspect = not nis <= self.gate(n_matched) or (
                n_extracted >= p.min_extracted
                and n_matched < p.min_matched_fraction * n_extracted)
        elif p.count_unmatched and n_extracted >= p.min_extracted:
            suspect = True
        else:
            self.suspect = None
            return self.lost                      # nothing to judge
        self.suspect = suspect
        self.streak = self.streak + 1 if suspect else 0
        self.lost = self.streak >= p.consecutive
        return self.lost

    def reset(self) -> None:
        """Forget the history (e.g. after re-initializing the pose)."""
        self.streak, self.lost, self.suspect = 0, False, None
