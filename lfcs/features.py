"""Line features extracted from a scan (sensor frame).

:class:`ObservedLines` is what extractors return and matchers consume; see
:mod:`lfcs.geometry` for the ``(rho, alpha)`` convention (``rho >= 0``,
``u(alpha)`` points from the sensor to the line).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ObservedLines"]


@dataclass(frozen=True, eq=False)
class ObservedLines:
    """K lines observed in one scan, sensor frame.

    Attributes
    ----------
    rho : ndarray, shape (K,)
        Distance of each infinite line from the sensor, metres (>= 0).
    alpha : ndarray, shape (K,)
        Direction of the perpendicular foot, radians in ``[-pi, pi)``.
    covariance : ndarray, shape (K, 2, 2)
        Covariance of ``(rho, alpha)``.
    n_points : ndarray of int, shape (K,)
        Points that support each line.
    start, end : ndarray, shape (K, 2)
        Extreme supporting points projected on the line, metres, in scan order.
    """

    rho: np.ndarray
    alpha: np.ndarray
    covariance: np.ndarray
    n_points: np.ndarray
    start: np.ndarray
    end: np.ndarray

    def __post_init__(self):
        k = np.asarray(self.rho).reshape(-1).shape[0]
        for name, dtype, shape in (("rho", float, (k,)), ("alpha", float, (k,)),
                                   ("covariance", float, (k, 2, 2)),
                                   ("n_points", np.int64, (k,)),
                                   ("start", float, (k, 2)), ("end", float, (k, 2))):
            arr = np.array(getattr(self, name), dtype=dtype, order="C").reshape(shape)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def __len__(self) -> int:
        return int(self.rho.shape[0])

    @classmethod
    def empty(cls) -> "ObservedLines":
        """No lines."""
        return cls(np.zeros(0), np.zeros(0), np.zeros((0, 2, 2)), np.zeros(0, np.int64),
                   np.zeros((0, 2)), np.zeros((0, 2)))

    @property
    def lengths(self) -> np.ndarray:
        """Supported segment lengths, metres."""
        d = self.end - self.start
        return np.hypot(d[:, 0], d[:, 1])

    def band(self, sigmas: float = 2.0, samples: int = 24, gain: float = 1.0):
        """The edges of each line's ``sigmas`` band along its segment.

        At a point ``s`` along line ``k`` (metres from the foot of the
        perpendicular) the line's position across itself has variance
        ``R_rr - 2 s R_ra + s^2 R_aa`` (residual ``d_rho - s d_alpha``).

        Parameters
        ----------
        sigmas : float
            Half-width in standard deviations.
        samples : int
            Points along each segment, from ``start`` to ``end``.
        gain : float
            Widening for pictures (1: true width).

        Returns
        -------
        outer, inner : ndarray, shape (K, samples, 2)
            The two edges, sensor frame, metres (``outer`` on the far side).
        """
        u = np.stack([np.cos(self.alpha), np.sin(self.alpha)], 1)
        v = np.stack([-u[:, 1], u[:, 0]], 1)
        a = np.einsum("ki,ki->k", self.start, v)
        b = np.einsum("ki,ki->k", self.end, v)
        s = a[:, None] + (b - a)[:, None] * np.linspace(0.0, 1.0, samples)[None, :]
        R = self.covariance
        var = R[:, None, 0, 0] - 2 * s * R[:, None, 0, 1] + s * s * R[:, None, 1, 1]
        half = sigmas * gain * np.sqrt(np.maximum(var, 0))
        centre = self.rho[:, None, None] * u[:, None, :] + s[:, :, None] * v[:, None, :]
        off = half[:, :, None] * u[:, None, :]
        return centre + off, centre - off

    def select(self, mask) -> "ObservedLines":
        """The lines where ``mask`` holds."""
        return ObservedLines(self.rho[mask], self.alpha[mask], self.covariance[mask],
                             self.n_points[mask], self.start[mask], self.end[mask])
