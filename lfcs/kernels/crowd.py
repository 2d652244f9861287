"""Compiled crowd of the simulator (numba): walking, entering, leaving, cross-sections.

``crowd_step`` advances every person by ``dt`` seconds (the model of
:mod:`lfcs.simulation.people`): velocity towards the goal at the person's own
speed, pushed away from people closer than the personal space and from
obstacle sides closer than ``wall_range``, capped at 1.2 times the preferred
speed; a move that would cross an obstacle side or end nearer than
``clearance`` is refused and a new goal chosen.  Goals are random free points
in line of sight.  At a goal a person starts leaving with probability
``leave_p`` (the goal becomes an entrance in sight); reaching it the person
leaves and a new one enters at a random entrance (so the count, the density,
stays).  ``cross_section_kernel`` is the compiled twin of
:func:`lfcs.simulation.people.cross_section`.

Geometry arrays are those of :class:`lfcs.simulation.navigation.WalkGeometry`;
every draw comes from the ``numpy.random.Generator`` passed in.  Metres,
seconds, radians.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["crowd_step", "random_goal", "cross_section_kernel", "obstacle_distance",
           "distance_field", "distance_bound"]

# indices into the ``params`` array
PERSONAL, LEAVE_P, STAT_LO, STAT_HI, SPEED_LO, SPEED_HI, MARGIN, CLEARANCE, WALL_RANGE = range(9)


@njit(cache=True)
def _point_segment(px, py, sx, sy, ex, ey):
    """Distance and nearest point of segment ``s-e`` to ``p``."""
    vx, vy = ex - sx, ey - sy
    L = vx * vx + vy * vy
    t = 0.0 if L <= 1e-18 else min(max(((px - sx) * vx + (py - sy) * vy) / L, 0.0), 1.0)
    qx, qy = sx + t * vx, sy + t * vy
    dx, dy = px - qx, py - qy
    return math.sqrt(dx * dx + dy * dy), qx, qy


@njit(cache=True)
def _cell(px, py, grid):
    ix, iy = int(math.floor((px - grid[0]) / grid[2])), int(math.floor((py - grid[1]) / grid[2]))
    if ix < 0 or iy < 0 or ix >= int(grid[3]) or iy >= int(grid[4]):
        return -1
    return ix * int(grid[4]) + iy


@njit(cache=True)
def distance_field(obs_s, obs_e, fgrid, reach):
    """Distance (m, capped at ``reach``) of every cell centre of the fine grid
    ``fgrid = (x0, y0, cell, nx, ny)`` to the nearest obstacle side, shape (nx, ny)."""
    x0, y0, h, nx, ny = fgrid[0], fgrid[1], fgrid[2], int(fgrid[3]), int(fgrid[4])
    out = np.full((nx, ny), reach)
    for k in range(obs_s.shape[0]):
        lox = max(int(math.floor((min(obs_s[k, 0], obs_e[k, 0]) - reach - x0) / h)), 0)
        hix = min(int(math.floor((max(obs_s[k, 0], obs_e[k, 0]) + reach - x0) / h)), nx - 1)
        loy = max(int(math.floor((min(obs_s[k, 1], obs_e[k, 1]) - reach - y0) / h)), 0)
        hiy = min(int(math.floor((max(obs_s[k, 1], obs_e[k, 1]) + reach - y0) / h)), ny - 1)
        for ix in range(lox, hix + 1):
            for iy in range(loy, hiy + 1):
                d, _, _ = _point_segment(x0 + (ix + 0.5) * h, y0 + (iy + 0.5) * h, obs_s[k, 0],
                                         obs_s[k, 1], obs_e[k, 0], obs_e[k, 1])
                if d < out[ix, iy]:
                    out[ix, iy] = d
    return out


@njit(cache=True)
def distance_bound(px, py, field, fgrid):
    """A lower bound (m) of the distance from ``p`` to the obstacles: the field at ``p``'s
    cell minus the half diagonal of a cell (0 outside the grid)."""
    ix = int(math.floor((px - fgrid[0]) / fgrid[2]))
    iy = int(math.floor((py - fgrid[1]) / fgrid[2]))
    if ix < 0 or iy < 0 or ix >= field.shape[0] or iy >= field.shape[1]:
        return 0.0
    return field[ix, iy] - 0.7072 * fgrid[2]


@njit(cache=True)
def obstacle_distance(px, py, obs_s, obs_e, grid, cell_start, cell_items, reach):
    """Distance (m) from ``p`` to the nearest obstacle side, exact below ``reach``
    (``reach`` when none is nearer)."""
    c = _cell(px, py, grid)
    best = reach
    if c < 0:
        return best
    for j in range(cell_start[c], cell_start[c + 1]):
        k = cell_items[j]
        d, _, _ = _point_segment(px, py, obs_s[k, 0], obs_s[k, 1], obs_e[k, 0], obs_e[k, 1])
        best = min(best, d)
    return best


@njit(cache=True)
def _crosses(ax, ay, bx, by, sx, sy, ex, ey):
    dx, dy, vx, vy = bx - ax, by - ay, ex - sx, ey - sy
    denom = dx * vy - dy * vx
    if abs(denom) <= 1e-12:
        return False
    wx, wy = sx - ax, sy - ay
    t = (wx * vy - wy * vx) / denom
    u = (wx * dy - wy * dx) / denom
    return 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0


@njit(cache=True)
def _walk_clear(ax, ay, bx, by, obs_s, obs_e, grid, cell_start, cell_items, reach):
    """The straight walk ``a -> b`` crosses no obstacle side (buckets of ``a`` when the
    walk is shorter than ``reach``, else every side)."""
    c = _cell(ax, ay, grid)
    if c >= 0 and math.hypot(bx - ax, by - ay) < reach:
        for j in range(cell_start[c], cell_start[c + 1]):
            k = cell_items[j]
            if _crosses(ax, ay, bx, by, obs_s[k, 0], obs_s[k, 1], obs_e[k, 0], obs_e[k, 1]):
                return False
        return True
    for k in range(obs_s.shape[0]):
        if _crosses(ax, ay, bx, by, obs_s[k, 0], obs_s[k, 1], obs_e[k, 0], obs_e[k, 1]):
            return False
    return True


@njit(cache=True)
def _inside(px, py, poly_s, poly_e):
    """Point in the free-space polygon(s) (even-odd crossings over all ring edges)."""
    inside = False
    for k in range(poly_s.shape[0]):
        ay, by = poly_s[k, 1], poly_e[k, 1]
        if (ay > py) != (by > py):
            x = poly_s[k, 0] + (py - ay) * (poly_e[k, 0] - poly_s[k, 0]) / (by - ay)
            if px < x:
                inside = not inside
    return inside


@njit(cache=True)
def _free_point(geo, params, rng):
    """A uniform point of the free space ``margin`` from every obstacle (200 tries):
    ``(found, x, y)``."""
    obs_s, obs_e, grid, cs, ci, reach, poly_s, poly_e, bounds = geo[:9]
    for _ in range(200):
        gx = rng.uniform(bounds[0], bounds[2])
        gy = rng.uniform(bounds[1], bounds[3])
        if (_inside(gx, gy, poly_s, poly_e)
                and obstacle_distance(gx, gy, obs_s, obs_e, grid, cs, ci, reach)
                >= params[MARGIN]):
            return True, gx, gy
    return False, 0.0, 0.0


@njit(cache=True)
def random_goal(px, py, geo, params, rng):
    """A uniform free point at least ``margin`` from every obstacle and in line of sight
    of ``p``; ``p`` itself after 50 failures.
    ``geo = (obs_s, obs_e, grid, cell_start, cell_items, reach, poly_s, poly_e, bounds,
    field, fgrid)`` (:class:`lfcs.simulation.navigation.WalkGeometry`)."""
    for _ in range(50):
        found, gx, gy = _free_point(geo, params, rng)
        if not found:
            return px, py
        if _walk_clear(px, py, gx, gy, geo[0], geo[1], geo[2], geo[3], geo[4], 0.0):
            return gx, gy
    return px, py


@njit(cache=True)
def _exit_goal(px, py, geo, entrances, rng):
    """A random entrance in line of sight of ``p`` (20 tries); ``(nan, nan)`` if none."""
    obs_s, obs_e, grid, cs, ci = geo[0], geo[1], geo[2], geo[3], geo[4]
    for _ in range(20):
        q = rng.integers(0, entrances.shape[0])
        if _walk_clear(px, py, entrances[q, 0], entrances[q, 1], obs_s, obs_e, grid, cs, ci, 0.0):
            return entrances[q, 0], entrances[q, 1]
    return np.nan, np.nan


@njit(cache=True)
def _push_people(pos, v, ps):
    """Add the mutual repulsion of people closer than ``ps`` to ``v`` (each pair once)."""
    P = pos.shape[0]
    ps2 = ps * ps
    for i in range(P):
        for j in range(i + 1, P):
            dx, dy = pos[i, 0] - pos[j, 0], pos[i, 1] - pos[j, 1]
            d2 = dx * dx + dy * dy
            if d2 < ps2:
                d = math.sqrt(d2)
                push = 2.0 * (ps - d) / max(d, 1e-6)
                v[i, 0] += push * dx
                v[i, 1] += push * dy
                v[j, 0] -= push * dx
                v[j, 1] -= push * dy


@njit(cache=True)
def _push_walls(i, pos, v, obs_s, obs_e, grid, cs, ci, field, fgrid, wr):
    """Add the push of obstacle sides nearer than ``wr`` to person ``i``'s velocity."""
    c = _cell(pos[i, 0], pos[i, 1], grid)
    if c < 0:
        return
    for jj in range(cs[c], cs[c + 1]):
        k = ci[jj]
        d, qx, qy = _point_segment(pos[i, 0], pos[i, 1], obs_s[k, 0], obs_s[k, 1],
                                   obs_e[k, 0], obs_e[k, 1])
        if d < wr:
            push = (wr - d) / max(d, 1e-6)
            v[i, 0] += push * (pos[i, 0] - qx)
            v[i, 1] += push * (pos[i, 1] - qy)


@njit(cache=True)
def _velocities(pos, goals, speeds, obs_s, obs_e, grid, cs, ci, field, fgrid, params):
    P = pos.shape[0]
    v = np.zeros((P, 2))
    dist = np.empty(P)
    for i in range(P):
        gx, gy = goals[i, 0] - pos[i, 0], goals[i, 1] - pos[i, 1]
        dist[i] = math.sqrt(gx * gx + gy * gy)
        f = speeds[i] / max(dist[i], 1e-9)
        v[i, 0], v[i, 1] = f * gx, f * gy
    _push_people(pos, v, params[PERSONAL])
    for i in range(P):
        if distance_bound(pos[i, 0], pos[i, 1], field, fgrid) < params[WALL_RANGE]:
            _push_walls(i, pos, v, obs_s, obs_e, grid, cs, ci, field, fgrid, params[WALL_RANGE])
        sp = math.sqrt(v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1])
        cap = max(speeds[i] * 1.2, 1e-9)
        if sp > cap:
            v[i, 0] *= cap / sp
            v[i, 1] *= cap / sp
    return v, dist


@njit(cache=True)
def _arrive(i, state, geo, entrances, params, rng, next_id):
    """Person ``i`` reached its goal: leave (a new person enters), start leaving, or walk on."""
    pos, goals, statures, speeds, phases, heading, leaving, ids = state
    if leaving[i] and entrances.shape[0]:
        q = rng.integers(0, entrances.shape[0])
        pos[i, 0], pos[i, 1] = entrances[q, 0], entrances[q, 1]
        statures[i] = rng.uniform(params[STAT_LO], params[STAT_HI])
        speeds[i] = rng.uniform(params[SPEED_LO], params[SPEED_HI])
        phases[i] = rng.uniform(0.0, 2.0 * math.pi)
        leaving[i], ids[i] = 0, next_id
        next_id += 1
    elif entrances.shape[0] and rng.random() < params[LEAVE_P]:
        gx, gy = _exit_goal(pos[i, 0], pos[i, 1], geo, entrances, rng)
        if not math.isnan(gx):
            goals[i, 0], goals[i, 1], leaving[i] = gx, gy, 1
            return next_id
    leaving[i] = 0
    goals[i, 0], goals[i, 1] = random_goal(pos[i, 0], pos[i, 1], geo, params, rng)
    return next_id


@njit(cache=True)
def _can_move(ax, ay, bx, by, obs_s, obs_e, grid, cs, ci, reach, clearance):
    """The walk ``a -> b`` crosses no obstacle side and ends ``clearance`` clear (exact)."""
    if not _walk_clear(ax, ay, bx, by, obs_s, obs_e, grid, cs, ci, reach):
        return False
    return obstacle_distance(bx, by, obs_s, obs_e, grid, cs, ci, reach) >= clearance


@njit(cache=True)
def crowd_step(state, dt, geo, entrances, params, rng, next_id):
    """Advance the crowd ``state = (pos (P, 2), goals (P, 2), statures, speeds, phases (P,),
    heading (P, 2) unit vectors, leaving (P,) int, ids (P,) int)`` in place by ``dt``
    seconds; returns the next free person id.  ``geo`` as in :func:`random_goal`,
    ``entrances`` (Q, 2)."""
    pos, goals, statures, speeds, phases, heading, leaving, ids = state
    obs_s, obs_e, grid, cs, ci, reach, field, fgrid = (geo[0], geo[1], geo[2], geo[3], geo[4],
                                                       geo[5], geo[9], geo[10])
    clearance = params[CLEARANCE]
    v, dist = _velocities(pos, goals, speeds, obs_s, obs_e, grid, cs, ci, field, fgrid, params)
    for i in range(pos.shape[0]):
        nx, ny = pos[i, 0] + v[i, 0] * dt, pos[i, 1] + v[i, 1] * dt
        if dist[i] < 0.3:
            next_id = _arrive(i, state, geo, entrances, params, rng, next_id)
        elif ((distance_bound(pos[i, 0], pos[i, 1], field, fgrid)
               > math.sqrt(v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]) * dt
                and distance_bound(nx, ny, field, fgrid) >= clearance)   # nothing near: free
              or _can_move(pos[i, 0], pos[i, 1], nx, ny, obs_s, obs_e, grid, cs, ci, reach,
                           clearance)):
            pos[i, 0], pos[i, 1] = nx, ny
            sp = math.sqrt(v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1])
            if sp > 0.0:
                heading[i, 0], heading[i, 1] = v[i, 0] / sp, v[i, 1] / sp
            phases[i] += 2.0 * math.pi * sp * dt / 1.4
        else:
            next_id = _blocked(i, state, geo, entrances, params, rng, next_id)
    return next_id


@njit(cache=True)
def _blocked(i, state, geo, entrances, params, rng, next_id):
    """Person ``i`` cannot move on: a new exit (if leaving) or a new goal."""
    pos, goals, leaving = state[0], state[1], state[6]
    if leaving[i]:
        gx, gy = _exit_goal(pos[i, 0], pos[i, 1], geo, entrances, rng)
        if not math.isnan(gx):
            goals[i, 0], goals[i, 1] = gx, gy
            return next_id
    leaving[i] = 0
    goals[i, 0], goals[i, 1] = random_goal(pos[i, 0], pos[i, 1], geo, params, rng)
    return next_id


@njit(cache=True)
def cross_section_kernel(height, pos, heading, statures, phases, centers, radii):
    """Circles the crowd shows at ``height`` metres written into ``centers`` (>= 2P, 2) and
    ``radii`` (>= 2P,); returns their count.  ``heading`` (P, 2): unit walking directions.
    Same circles and order as :func:`lfcs.simulation.people.cross_section`."""
    n = 0
    P = pos.shape[0]
    for side in (1.0, -1.0):                # legs first: all left legs, then all right
        for i in range(P):
            if height < 0.47 * statures[i]:
                fx, fy = heading[i, 0], heading[i, 1]
                sw = 0.15 * math.sin(phases[i])
                centers[n, 0] = pos[i, 0] + side * (0.1 * -fy + sw * fx)
                centers[n, 1] = pos[i, 1] + side * (0.1 * fx + sw * fy)
                radii[n] = 0.06
                n += 1
    for lo, hi, r in ((0.47, 0.82, 0.18), (0.82, 0.87, 0.06), (0.87, 1.0, 0.09)):
        for i in range(P):
            s = statures[i]
            if height >= lo * s and ((height < hi * s) if hi < 1.0 else (height <= s)):
                centers[n, 0], centers[n, 1] = pos[i, 0], pos[i, 1]
                radii[n] = r
                n += 1
    return n
