"""A seeded simulation scenario: the world, the crowd, the robot's route and the random
streams, all from one seed -- what ``lfcs simulate`` and ``lfcs signoff`` run.

The seed's :class:`numpy.random.SeedSequence` is spawned into independent
streams: 0 the world (clutter), 1 the crowd, 2 the route, the odometry and the
first laser, 3, 4, ... each further laser.  Adding a laser therefore changes
nothing in the first laser's stream.  With ``keyed=True`` (:meth:`Scenario.streams`)
each laser's noise stream is keyed by its height instead and the odometry keeps
stream 2: a laser's log then does not depend on which other lasers are simulated
(what ``lfcs signoff`` uses, so a height's row does not depend on the other
heights).  Metres, radians, seconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from lfcs.errors import ConfigError, InputError
from lfcs.linemap import LineMap
from lfcs.simulation.people import Crowd
from lfcs.simulation.robot import OdometrySpec, route_poses, simulate_streams
from lfcs.simulation.world import World, make_world

__all__ = ["Scenario", "build_scenario"]

#: First spawn key of the height-keyed laser streams (far from the indexed ones).
_KEYED = 1 << 20


@dataclass
class Scenario:
    """A world with its crowd, the true poses at the odometry rate and one generator per
    laser (``rngs[0]`` also drew the route and draws the odometry)."""

    world: World
    crowd: Crowd | None
    poses: np.ndarray
    rngs: list
    odometry: OdometrySpec
    seed: int = 0

    def streams(self, lasers, *, keyed: bool = False):
        """:func:`~lfcs.simulation.robot.simulate_streams` of this scenario (run once: the
        crowd and the generators advance); ``keyed``: each laser's noise from a stream
        of its own height (millimetres) and the odometry from ``rngs[0]``."""
        lasers = list(lasers)
        if not keyed:
            return simulate_streams(self.world, self.crowd, self.poses, lasers=lasers,
                                    odometry=self.odometry, rngs=self.rngs[:len(lasers)])
        keys = [(_KEYED, int(round(laser.height * 1000))) for laser in lasers]
        rngs = [np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=k))
                for k in keys]
        return simulate_streams(self.world, self.crowd, self.poses, lasers=lasers,
                                odometry=self.odometry, rngs=rngs, odometry_rng=self.rngs[0])


def _check_route(world: World, route) -> None:
    if isinstance(route, str):
        return
    inside = shapely.contains_xy(world.free, *np.asarray(route, float).T)
    if not inside.all():
        bad = route[int(np.argmin(inside))]
        raise ConfigError(None, f"--route: waypoint {bad[0]:g},{bad[1]:g} is not in the "
                                "map's free space")


def build_scenario(linemap: LineMap, *, seed: int, seconds: float, route="random",
                   people: int = 0, clutter: float = 0.0, lasers: int = 1,
                   odometry: OdometrySpec = OdometrySpec(), speed: float = 0.5,
                   source=None) -> Scenario:
    """The scenario of ``seed`` on ``linemap``.

    Parameters
    ----------
    linemap : LineMap
        The whole map (faces with their height intervals).
    seed : int
    seconds : float
        Duration, seconds.
    route : {"random", "still"} or array_like, shape (W, 2)
        See :func:`~lfcs.simulation.robot.route_poses`.
    people : int
        People walking at once.
    clutter : float
        Unmapped boxes per 100 m² of free space.
    lasers : int
        Lasers on the robot (one generator each).
    odometry : OdometrySpec
    speed : float
        Robot speed, m/s.
    source : str, optional
        The map's file name, for error messages.

    Raises
    ------
    InputError
        The free space is too small for the people or the clutter.
    ConfigError
        A waypoint is outside the free space.
    """
    seqs = np.random.SeedSequence(seed).spawn(2 + max(int(lasers), 1))
    world_rng, crowd_rng, *rngs = (np.random.default_rng(s) for s in seqs)
    try:
        world = make_world(linemap, clutter=clutter, rng=world_rng)
        crowd = Crowd(world, people, crowd_rng) if people else None
    except ValueError as exc:
        raise InputError(source, f"{exc} (--people {people}, --clutter {clutter})") from None
    _check_route(world, route)
    poses = route_poses(world, route, seconds, 1.0 / odometry.rate, rngs[0], speed=speed)
    return Scenario(world, crowd, poses, rngs, odometry, seed)

