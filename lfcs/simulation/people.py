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
speed, pushed away from each other (under ``personal_space``) and from walls
and clutter (under ``wall_range``), never crossing an obstacle.  People enter
and leave through the world's entrances (door gaps of the free space, else
its whole boundary, :mod:`lfcs.simulation.navigation`): a person reaching a
goal starts leaving with probability ``leave_probability`` (walks to an
entrance in sight) and, once there, leaves while a new person (new stature
and speed) enters at a random entrance, so the number of people, the
density, stays.  The step is compiled (:mod:`lfcs.kernels.crowd`); every
draw comes from the ``rng`` passed in.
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
        Probability that a person reaching a goal walks out (a new one enters).
    wall_range : float
        Distance under which walls and clutter push a person away, metres.
    clearance : float
        Nearest a person's axis comes to an obstacle, metres.
    margin : float
        Goals and start points are this far from every obstacle, metres.
    """

    stature: tuple[float, float] = (1.55, 1.95)
    speed: tuple[float, float] = (0.9, 1.5)
    personal_space: float = 0.7
    leave_probability: float = 0.2
    wall_range: float = 0.35
    clearance: float = 0.25
    margin: float = 0.4

    def array(self) -> np.ndarray:
        """The kernel's ``params`` vector (:mod:`lfcs.kernels.crowd`)."""
        return np.array([self.personal_space, self.leave_probability, *self.stature,
                         *self.speed, self.margin, self.clearance, self.wall_range], float)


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
        Gives free points (``sample_free``) and the walk geometry (``walk``).
    count : int
    rng : numpy.random.Generator
    params : CrowdParams

    Attributes
    ----------
    positions, goals : ndarray, shape (P, 2)
        Metres.
    statures, speeds, phases : ndarray, shape (P,)
        Metres, m/s, radians (gait).
    heading : ndarray, shape (P, 2)
        Unit walking directions (:attr:`headings` in radians).
    leaving : ndarray, shape (P,), int
        1 while walking out to an entrance.
    ids : ndarray, shape (P,), int
        Identity of each person (a new person entering gets a new id).
    """

    def __init__(self, world, count: int, rng, params: CrowdParams = CrowdParams()):
        from lfcs.kernels.crowd import random_goal

        self.world, self.rng, self.params = world, rng, params
        self._geo = world.walk.kernel_args
        self._params = params.array()
        self.positions = np.ascontiguousarray(world.sample_free(rng, count, margin=params.margin))
        self.statures = rng.uniform(*params.stature, count)
        self.speeds = rng.uniform(*params.speed, count)
        self.phases = rng.uniform(0, 2 * math.pi, count)
        th = rng.uniform(-math.pi, math.pi, count)
        self.heading = np.ascontiguousarray(np.stack([np.cos(th), np.sin(th)], -1))
        self.goals = np.array([random_goal(p[0], p[1], self._geo, self._params, rng)
                               for p in self.positions], float).reshape(-1, 2)
        self.leaving = np.zeros(count, np.int64)
        self.ids = np.arange(count, dtype=np.int64)
        self.next_id = count
        self._centers, self._radii = np.zeros((2 * count, 2)), np.zeros(2 * count)

    def __len__(self) -> int:
        return self.positions.shape[0]

    @property
    def state(self) -> tuple:
        """The arrays the kernel updates in place (positions, goals, statures, speeds,
        phases, heading, leaving, ids)."""
        return (self.positions, self.goals, self.statures, self.speeds, self.phases,
                self.heading, self.leaving, self.ids)

    @property
    def headings(self) -> np.ndarray:
        """Walking directions, radians, shape (P,)."""
        return np.arctan2(self.heading[:, 1], self.heading[:, 0])

    @property
    def kernel_args(self) -> tuple:
        """``(state, geo, entrances, params, rng, next_id)`` for
        :func:`lfcs.kernels.crowd.crowd_step`."""
        return self.state, self._geo, self.entrances, self._params, self.rng, self.next_id

    @property
    def entrances(self) -> np.ndarray:
        """Where people enter and leave, shape (Q, 2), metres."""
        return self.world.walk.entrances

    def step(self, dt: float) -> None:
        """Advance every person by ``dt`` seconds."""
        from lfcs.kernels.crowd import crowd_step

        if len(self):
            self.next_id = crowd_step(self.state, float(dt), self._geo, self.entrances,
                                      self._params, self.rng, self.next_id)

    def at_height(self, height: float):
        """Circles ``(centers (C, 2), radii (C,))`` the crowd shows at ``height`` metres."""
        from lfcs.kernels.crowd import cross_section_kernel

        n = cross_section_kernel(float(height), self.positions, self.heading, self.statures,
                                 self.phases, self._centers, self._radii)
        return self._centers[:n].copy(), self._radii[:n].copy()
