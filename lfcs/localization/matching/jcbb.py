"""Jointly compatible line matching: the ``jcbb`` matcher.

Nearest-neighbour matching (:class:`lfcs.localization.matching.nearest.MahalanobisMatcher`)
pairs each observed line alone; with a wide pose covariance several map
lines pass each line's gate and the nearest is often wrong, with nothing
checking that the scan's pairings agree with each other.  :class:`JcbbMatcher`
accepts pairings only **together**: joint compatibility branch and bound
(Neira & Tardos, "Data association in stochastic mapping using the joint
compatibility test", IEEE T-RA 17(6), 2001) over the individually compatible
pairs, on the linear ``(rho, alpha)`` measurement model of :mod:`lfcs.localization.ekf`.

A hypothesis (one map line or none per observed line) is jointly compatible
when the NIS of all its innovations stacked, ``nu^T (H P H^T + R)^-1 nu``
with ``R`` block-diagonal (observed + map line noise, map lines taken as
independent), is within ``chi2_quantile(joint_probability, 2 m)`` for its
``m`` pairs.  The chosen hypothesis has the most pairings, then the smallest
joint NIS.  The search is exponential in the worst case: ``max_nodes`` bounds
the joint tests per scan, after which the best hypothesis found so far is
returned (the pairs are still jointly compatible, maybe not the most).
"""

from __future__ import annotations

import functools

import numpy as np
from pydantic import Field

from lfcs.features import ObservedLines
from lfcs.gating import chi2_quantile
from lfcs.linemap import LineMap
from lfcs.localization.matching.nearest import MatcherParams, PreparedMap, prepare_map

__all__ = ["JcbbParams", "JcbbMatcher", "joint_thresholds"]


class JcbbParams(MatcherParams):
    """Parameters of the ``jcbb`` matcher (those of ``mahalanobis-nn`` and the joint test)."""

    joint_probability: float = Field(0.99, gt=0, lt=1,
                                     description="joint gate: chi-square 2m-dof probability")
    max_nodes: int = Field(2000, ge=1, description="joint tests per scan before giving up")
    shared_map_lines: bool = Field(
        True, description="several observed segments may pair with one map line (a wall "
        "broken by an occluder)")


@functools.cache
def joint_thresholds(probability: float, count: int) -> np.ndarray:
    """``t[m] = chi2_quantile(probability, 2 m)`` for ``m = 0 .. count`` (``t[0] = 0``)."""
    out = np.zeros(count + 1)
    for m in range(1, count + 1):
        out[m] = chi2_quantile(probability, 2 * m)
    out.setflags(write=False)
    return out


class JcbbMatcher:
    """The ``jcbb`` :class:`~lfcs.components.Matcher` (see the module docstring).

    ``match`` takes the predicted **sensor** pose in the map and its (3, 3)
    covariance and returns ``(obs_index, map_index)`` sorted by observed line.
    After each call :attr:`last_nis` and :attr:`last_nodes` hold the chosen
    hypothesis' joint NIS and the joint tests spent.
    """

    def __init__(self, params: JcbbParams | None = None):
        self.params = params or JcbbParams()
        self.threshold = chi2_quantile(self.params.probability, 2)
        self.last_nis = 0.0
        self.last_nodes = 0

    def prepare(self, linemap: LineMap) -> PreparedMap:
        """Precompute line arrays and the grid index of ``linemap``."""
        return prepare_map(linemap, self.params.index, self.params.cell_size)

    def pairs(self, prepared: PreparedMap, observed: ObservedLines, pose, pose_cov):
        """Individually compatible pairs: ``(obs, map, data)`` of
        :func:`lfcs.kernels.matching.gated_pairs`."""
        p = self.params
        state = np.empty(15)
        state[:3] = pose[0], pose[1], pose[2]
        state[3:12] = np.asarray(pose_cov, float).reshape(9)
        state[12:] = p.overlap_tolerance, p.max_distance, self.threshold
        return _kernels()[0](*prepared.columns, observed.rho, observed.alpha,
                             observed.covariance, observed.start, observed.end, state)

    def match(self, prepared: PreparedMap, observed: ObservedLines, pose, pose_cov):
        """The jointly compatible pairing with the most pairs.

        Parameters
        ----------
        prepared : PreparedMap
        observed : ObservedLines
            K lines, sensor frame.
        pose : array_like, shape (3,)
            Predicted sensor pose in the map, metres and radians.
        pose_cov : array_like, shape (3, 3)

        Returns
        -------
        obs_index, map_index : ndarray of int, shape (m,)
        """
        empty = np.zeros(0, np.intp)
        self.last_nis, self.last_nodes = 0.0, 0
        k = len(observed)
        if k == 0 or len(prepared) == 0:
            return empty, empty
        p_obs, p_map, data = self.pairs(prepared, observed, pose, pose_cov)
        if p_obs.size == 0:
            return empty, empty
        p = self.params
        thr = joint_thresholds(p.joint_probability, k)
        chosen, nis, nodes = _kernels()[1](p_obs, p_map, data, k, len(prepared),
                                           np.asarray(pose_cov, float), thr, p.max_nodes,
                                           p.shared_map_lines)
        self.last_nis, self.last_nodes = float(nis), int(nodes)
        chosen = chosen[np.argsort(p_obs[chosen], kind="stable")]
        return p_obs[chosen], p_map[chosen]


@functools.cache
def _kernels():
    """``(gated_pairs, jcbb_kernel)``, imported (with numba) on first use."""
    from lfcs.kernels.jcbb import jcbb_kernel
    from lfcs.kernels.matching import gated_pairs

    return gated_pairs, jcbb_kernel
