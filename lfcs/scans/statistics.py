"""Statistics of a scan indicator over time, and the ranking of scanning heights.

:class:`RunningStats` (Welford, streaming) gives the mean and variance of
each indicator of :mod:`lfcs.scans.unevenness` over a log; :func:`rank_heights`
orders the heights by them (paper §3, Table 1).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["RunningStats", "HeightScore", "rank_heights"]



@dataclass
class RunningStats:
    """Streaming mean and variance of ``k`` quantities (Welford/Chan), skipping ``NaN``.

    Attributes
    ----------
    count : ndarray of int, shape (k,)
    mean : ndarray, shape (k,)
    m2 : ndarray, shape (k,)
        Sum of squared deviations from the mean.
    """

    k: int
    count: np.ndarray = field(default=None)
    mean: np.ndarray = field(default=None)
    m2: np.ndarray = field(default=None)

    def __post_init__(self):
        self.count = np.zeros(self.k, np.int64) if self.count is None else self.count
        self.mean = np.zeros(self.k) if self.mean is None else self.mean
        self.m2 = np.zeros(self.k) if self.m2 is None else self.m2

    def update(self, values) -> "RunningStats":
        """Add one sample ``(k,)`` or a batch ``(m, k)``; returns ``self``."""
        x = np.asarray(values, float).reshape(-1, self.k)
        ok = np.isfinite(x)
        n_b = np.count_nonzero(ok, axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean_b = np.where(ok, x, 0.0).sum(axis=0) / np.maximum(n_b, 1)
            m2_b = (np.where(ok, x - mean_b, 0.0) ** 2).sum(axis=0)
        n = self.count + n_b
        delta = mean_b - self.mean
        share = np.where(n > 0, n_b / np.maximum(n, 1), 0.0)
        self.m2 = self.m2 + m2_b + delta * delta * self.count * share
        self.mean = self.mean + delta * share
        self.count = n
        return self

    def variance(self, ddof: int = 0) -> np.ndarray:
        """Variance over the samples (``ddof=0``: population), ``NaN`` when too few."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self.count > ddof, self.m2 / (self.count - ddof), np.nan)


@dataclass(frozen=True)
class HeightScore:
    """A candidate scanning height's time statistics of U and its rank (1 = the LFCS)."""

    height: object
    mean: float
    variance: float
    rank: int = 0


def rank_heights(scores, *, tie_tolerance: float = 0.0):
    """Rank candidate heights: lowest mean U first, ties broken by lower time variance.

    Parameters
    ----------
    scores : iterable of (height, mean_U, variance_U)
    tie_tolerance : float
        Means within this of the first of a group count as tied.

    Returns
    -------
    list of HeightScore
        In rank order; heights with an undefined mean come last.
    """
    items = [HeightScore(h, float(m), float(v)) for h, m, v in scores]
    items.sort(key=lambda s: (not np.isfinite(s.mean), s.mean if np.isfinite(s.mean) else 0.0))
    groups, ranked = [], []
    for s in items:
        if groups and np.isfinite(s.mean) and abs(s.mean - groups[-1][0].mean) <= tie_tolerance:
            groups[-1].append(s)
        else:
            groups.append([s])
    for group in groups:
        group.sort(key=lambda s: s.variance if np.isfinite(s.variance) else np.inf)
        ranked.extend(group)
    return [HeightScore(s.height, s.mean, s.variance, i + 1) for i, s in enumerate(ranked)]
