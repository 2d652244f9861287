"""People of the crowd simulator: height-dependent cross-sections and walking.

A person is a vertical body whose horizontal cross-section depends on the
scanning height ``h`` and the person's stature ``s`` (metres):

* ``h < 0.47 s``: two legs, circles of radius 0.06 m, 0.1 m either side of the
  body axis, swinging ±0.15 m forward and back with the gait;
* ``0.47 s <= h < 0.82 s``: the torso, a circle of radius 0.18 m (an
  ellipse approximated by a circle);
* ``0.82 s <= h < 0.87 s``: the neck, radius 0.06 m;
* ``0.87 s <= h <= s``: the head, radius 0.09 m;
* ``h > s``: nothing (a laser above people's heads does not see them).

:class:`Crowd` walks people between random goals through the free space
(straight lines of sight that cross no obstacle), at their own preferred
speed, slowing and side-stepping to avoid each other; a person who reaches a
goal leaves with probability ``leave_probability`` and a new one enters at a
random free point.  Every draw comes from the ``rng`` passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["CrowdParams", "Crowd", "cross_section"]

LEG_RADIUS, TORSO_RADIUS, NECK_RADIUS, HEAD_RADIUS = 0.06, 0.18, 0.06, 0.09


@dataclass(frozen=True)
class CrowdParams:
    """Parameters of the crowd (metres, seconds).

    Attributes
    ----------
    stature : (float, float)
        Statures drawn uniformly in this interval, metres (default 1.55-1.95).
    speed : (float, float)
        Preferred walking speeds drawn uniformly, m/s (default 0.9-1.5).
    personal_space : float
        Distance under which two people repel each other, metres.
    leave_probability : float
        Probability that a person reaching a goal leaves (a new one enters).
    """

    stature: tuple[float, float] = (1.55, 1.95)
    speed: tuple[float, float] = (0.9, 1.5)
    personal_space: float = 0.7
    leave_probability: float = 0.2


def cross_section(height: float, positions, headings, statures, phases):
    """Circles people show a scanning plane at ``height`` metres.

    Parameters
    ----------
    height : float
    positions : ndarray, shape (P, 2)
    headings, statures, phases : ndarray, shape (P,)
        Walking direction (radians), stature (metres), gait phase (radians).

    Returns
    -------
    centers : ndarray, shape (C, 2)
    radii : ndarray, shape (C,)
    """
    pos, th, s = np.asarray(positions, float).reshape(-1, 2), np.asarray(headings), np.asarray(statures)
    fwd = np.stack([np.cos(th), np.sin(th)], -1)
    left = np.stack([-fwd[:, 1], fwd[:, 0]], -1)
    legs = height < 0.47 * s
    swing = (0.15 * np.sin(np.asarray(phases)))[:, None]
    parts = [pos[legs] + 0.1 * left[legs] + swing[legs] * fwd[legs],
             pos[legs] - 0.1 * left[legs] - swing[legs] * fwd[legs]]
    radii = [np.full(2 * legs.sum(), LEG_RADIUS)]
    for lo, hi, r in ((0.47, 0.82, TORSO_RADIUS), (0.82, 0.87, NECK_RADIUS), (0.87, 1.0, HEAD_RADIUS)):
        m = (height >= lo * s) & ((height < hi * s) if hi < 1.0 else (height <= s))
        parts.append(pos[m])
        radii.append(np.full(m.sum(), r))
    return np.concatenate(parts).reshape(-1, 2), np.concatenate(radii)


class Crowd:
    """``count`` people walking in a world (see the module docstring).

    Parameters
    ----------
    world : lfcs.simulation.world.World
        Gives free points (``sample_free``) and line-of-sight checks (``clear_path``).
    count : int
    rng : numpy.random.Generator
    params : CrowdParams
    """

    def __init__(self, world, count: int, rng, params: CrowdParams = CrowdParams()):
        self.world, self.rng, self.params = world, rng, params
        self.positions = world.sample_free(rng, count, margin=0.4)
        self.statures = rng.uniform(*params.stature, count)
        self.speeds = rng.uniform(*params.speed, count)
        self.phases = rng.uniform(0, 2 * math.pi, count)
        self.headings = rng.uniform(-math.pi, math.pi, count)
        self.goals = np.array([self._goal(p) for p in self.positions]).reshape(-1, 2)

    def __len__(self) -> int:
        return self.positions.shape[0]

    def _goal(self, position):
        for _ in range(50):
            goal = self.world.sample_free(self.rng, 1, margin=0.4)[0]
            if self.world.clear_path(position, goal, clearance=0.3):
                return goal
        return np.asarray(position, float).copy()

    def _enter(self, i: int) -> None:
        self.positions[i] = self.world.sample_free(self.rng, 1, margin=0.4)[0]
        self.statures[i] = self.rng.uniform(*self.params.stature)
        self.speeds[i] = self.rng.uniform(*self.params.speed)

    def _velocities(self):
        to_goal = self.goals - self.positions
        dist = np.linalg.norm(to_goal, axis=1, keepdims=True)
        v = self.speeds[:, None] * to_goal / np.maximum(dist, 1e-9)
        if len(self) > 1:
            diff = self.positions[:, None] - self.positions[None]          # (P, P, 2)
            d = np.linalg.norm(diff, axis=-1)
            np.fill_diagonal(d, np.inf)
            push = np.clip(self.params.personal_space - d, 0.0, None) / np.maximum(d, 1e-6)
            v = v + 2.0 * (push[..., None] * diff).sum(1)
        return v, dist[:, 0]

    def step(self, dt: float) -> None:
        """Advance every person by ``dt`` seconds."""
        if len(self) == 0:
            return
        v, dist = self._velocities()
        speed = np.linalg.norm(v, axis=1)
        cap = np.maximum(self.speeds * 1.2, 1e-9)
        v = v * np.minimum(1.0, cap / np.maximum(speed, 1e-9))[:, None]
        for i in range(len(self)):
            nxt = self.positions[i] + v[i] * dt
            if dist[i] < 0.3:
                if self.rng.random() < self.params.leave_probability:
                    self._enter(i)
                self.goals[i] = self._goal(self.positions[i])
            elif self.world.clear_path(self.positions[i], nxt, clearance=0.25):
                self.positions[i] = nxt
                self.headings[i] = math.atan2(v[i, 1], v[i, 0])
                self.phases[i] += 2 * math.pi * np.linalg.norm(v[i]) * dt / 1.4
            else:
                self.goals[i] = self._goal(self.positions[i])

    def at_height(self, height: float):
        """Circles ``(centers (C, 2), radii (C,))`` the crowd shows at ``height`` metres."""
        return cross_section(height, self.positions, self.headings, self.statures, self.phases)
