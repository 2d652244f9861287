"""Shared helpers of the conformance kit: the kit's inputs and assertions."""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np

from lfcs.linemap import LineMap
from lfcs.scans.scan import LaserScan

__all__ = ["synthetic_scans", "synthetic_linemap", "synthetic_context",
           # the checks' shared helpers (for the kit's own modules)
           "fail", "require", "context_kwargs", "scan_list", "same_scan", "copy_scan", "check_spd",
           "check_angle", "fingerprint"]

_TAU = 2.0 * math.pi


def fail(component, problem: str):
    """Raise the kit's :class:`AssertionError`, naming the component's type."""
    raise AssertionError(f"{type(component).__name__}: {problem}")


def require(component, condition, problem: str):
    """:func:`fail` with ``problem`` unless ``condition`` holds."""
    if not bool(condition):
        fail(component, problem)


def synthetic_linemap() -> LineMap:
    """A 10 m x 8 m room with one square pillar (free space inside the room)."""
    from lfcs.simulation.simple import room_map

    return room_map(10.0, 8.0, pillars=((6.5, 5.0, 0.6),))


def synthetic_context(t: float = 0.0, motion=None):
    """The :class:`~lfcs.components.ScanContext` of the synthetic scans: the room of
    :func:`synthetic_linemap` and the pose ``(3, 2.5, 0.3)`` they were taken at."""
    from lfcs.components import ScanContext
    from lfcs.noise import PolarNoise

    return ScanContext(t, np.array([3.0, 2.5, 0.3]), np.diag([0.05**2, 0.05**2, 0.02**2]),
                       synthetic_linemap(), PolarNoise(), motion)


def context_kwargs(component, method: str, **context) -> dict:
    """``{"context": synthetic_context()}`` when the component's method takes one."""
    from lfcs.components import takes_context

    return {"context": synthetic_context(**context)} if takes_context(component, method) else {}


def synthetic_scans(seed: int = 0) -> dict[str, LaserScan]:
    """Scans every component should survive, by name.

    ``room`` (181 beams, 180 deg, paper noise), ``room-360`` (720 beams from
    ``-pi``: lines cross the seam), ``nan-laden`` (a third of the beams NaN,
    0 or inf), ``single-wall`` (noise-free, one wall 2 m ahead),
    ``no-returns`` (every beam invalid) and ``three-beams``.  All carry a
    ``time_increment`` so de-skewing filters have work to do.
    """
    from lfcs.simulation.simple import raycast

    rng = np.random.default_rng(seed)
    room = synthetic_linemap()
    pose = (3.0, 2.5, 0.3)
    scans = {
        "room": raycast(room, pose, rng=rng, range_max=30.0),
        "room-360": raycast(room, pose, n_beams=720, angle_min=-math.pi,
                            angle_increment=_TAU / 720, rng=rng),
    }
    messy = scans["room"].ranges.copy()
    picks = rng.choice(messy.size, messy.size // 3, replace=False)
    messy[picks] = rng.choice([np.nan, 0.0, np.inf], picks.size)
    scans["nan-laden"] = scans["room"].with_ranges(messy)
    wall = LineMap.from_faces([[2.0, -20.0]], [[2.0, 20.0]], [[-1.0, 0.0]])
    scans["single-wall"] = raycast(wall, (0.0, 0.0, 0.0), noise=None, range_max=30.0)
    scans["no-returns"] = LaserScan(np.full(181, np.nan), -math.pi / 2, math.pi / 180, 0.0, 30.0)
    scans["three-beams"] = LaserScan([2.0, 2.0, 2.0], -0.01, 0.01, 0.0, 30.0)
    return {k: _timed(s, 1.0 / 75 / max(len(s), 1)) for k, s in scans.items()}


def _timed(scan: LaserScan, time_increment: float) -> LaserScan:
    return LaserScan(scan.ranges, scan.angle_min, scan.angle_increment, scan.range_min,
                     scan.range_max, scan.stamp, time_increment)


def scan_list(scans):
    if scans is None:
        return list(synthetic_scans().items())
    if isinstance(scans, dict):
        return list(scans.items())
    return [(f"scan {i}", s) for i, s in enumerate(scans)]


def same_scan(a: LaserScan, b: LaserScan) -> bool:
    return (np.array_equal(a.ranges, b.ranges, equal_nan=True)
            and (a.angle_min, a.angle_increment, a.range_min, a.range_max, a.stamp,
                 a.time_increment) == (b.angle_min, b.angle_increment, b.range_min,
                                       b.range_max, b.stamp, b.time_increment))


def copy_scan(scan: LaserScan) -> LaserScan:
    return scan.with_ranges(scan.ranges.copy())


def check_spd(component, covs, what: str):
    covs = np.asarray(covs, float)
    require(component, np.all(np.isfinite(covs)), f"{what}: covariance not finite")
    if covs.size == 0:
        return
    asym = np.abs(covs - np.swapaxes(covs, -1, -2)).max()
    scale = max(np.abs(covs).max(), 1e-300)
    require(component, asym <= 1e-9 * scale,
           f"{what}: covariance not symmetric (|C - C^T| = {asym:.3g})")
    eig = np.linalg.eigvalsh(0.5 * (covs + np.swapaxes(covs, -1, -2)))
    require(component, np.all(eig > 0), f"{what}: covariance not positive definite "
                                       f"(smallest eigenvalue {eig.min():.3g})")


def check_angle(component, angle, what: str):
    angle = np.asarray(angle, float)
    require(component, np.all(np.isfinite(angle)), f"{what}: not finite")
    outside = angle[(angle < -math.pi) | (angle >= math.pi)]
    require(component, outside.size == 0, f"{what}: angle outside [-pi, pi) (got {outside[:3]})")


def fingerprint(path: Path) -> str:
    digest = hashlib.sha256()
    files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    for f in files:
        digest.update(str(f).encode())
        digest.update(f.read_bytes())
    return digest.hexdigest()
