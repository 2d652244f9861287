"""Maps from logs: extraction over scans, keyframes and the refine loop (pure).

``refine`` alternates localization and mapping: every scan of a raw log is
localized against the current map by the :class:`~lfcs.localization.pipeline.Pipeline`,
the map is rebuilt from those poses (:func:`lfcs.localization.mapbuild.build.
build_line_map`), and so on.  Inputs are in-memory events and arrays; the
CLI (``lfcs build-map``) reads and writes the files.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from lfcs.geometry import angle_diff
from lfcs.localization.mapbuild.build import MapBuildParams, build_line_map
from lfcs.localization.se2 import compose, invert
from lfcs.scans.scan import ScanEvent

__all__ = ["Localized", "RefineStep", "extract_scans", "keyframes", "odometry_to_map",
           "localize", "refine_map"]


class Localized(NamedTuple):
    """A localized run: per scan ``t`` (N,) s, ``poses`` (N, 3) m/rad, ``lost`` (N,) bool."""

    t: np.ndarray
    poses: np.ndarray
    lost: np.ndarray


def extract_scans(scans, filters, extractor) -> list:
    """The extractor's lines of every scan, after the scan filters (no de-skew).

    Parameters
    ----------
    scans : sequence of LaserScan
    filters : sequence of ScanFilter
    extractor : LineExtractor

    Returns
    -------
    list of ObservedLines, one per scan
    """
    out = []
    for scan in scans:
        for f in filters:
            scan = f.apply(scan, None)
        out.append(extractor.extract(scan))
    return out


def keyframes(poses, min_translation: float = 0.0, min_rotation: float = 0.0) -> np.ndarray:
    """Indices of the poses (N, 3) that moved ``min_translation`` m or ``min_rotation``
    rad from the previous kept one (the first is always kept)."""
    poses = np.asarray(poses, float).reshape(-1, 3)
    if not len(poses):
        return np.zeros(0, np.int64)
    keep, last = [0], poses[0]
    for i in range(1, len(poses)):
        p = poses[i]
        if (math.hypot(p[0] - last[0], p[1] - last[1]) >= min_translation
                or abs(float(angle_diff(p[2], last[2]))) >= min_rotation):
            keep.append(i)
            last = p
    return np.array(keep, np.int64)


def odometry_to_map(map_pose, odom_pose) -> np.ndarray:
    """The transform ``T`` with ``map_pose = T (+) odom_pose`` (one scan known in both)."""
    return compose(map_pose, invert(odom_pose))


def localize(pipeline, events, initial_pose, initial_cov=None) -> Localized:
    """Run ``pipeline`` over ``events`` from ``initial_pose`` (the first scan's pose)."""
    t, poses, lost = [], [], []
    for rec in pipeline.run(events, initial_pose=initial_pose, initial_cov=initial_cov):
        t.append(rec.t)
        poses.append((rec.x, rec.y, rec.theta))
        lost.append(rec.lost)
    return Localized(np.array(t), np.array(poses).reshape(-1, 3), np.array(lost, bool))


class RefineStep(NamedTuple):
    """One iteration of :func:`refine_map`: the ``localized`` run, the ``linemap`` after it,
    the ``lost`` fraction of its scans, the faces ``kept`` from the previous map where
    the new one has none, and whether the loop ``stopped`` there (the map not rebuilt)."""

    iteration: int
    localized: Localized
    linemap: object
    lost: float
    kept: int
    stopped: bool


def refine_map(linemap, make_pipeline, events, scan_lines, initial_pose, iterations: int,
               params: MapBuildParams | None = None, offset=(0.0, 0.0, 0.0),
               min_translation: float = 0.0, min_rotation: float = 0.0, meta=None,
               on_iteration=None, initial_cov=None, max_lost: float = 0.05):
    """Localize the raw log against the map, rebuild the map from it, ``iterations`` times.

    A rebuilt map never loses the walls seen only where the track was lost: each face
    of the previous map that no rebuilt face describes
    (:func:`~lfcs.localization.mapbuild.merge.faces_not_in`) is kept.  When more than
    ``max_lost`` of the scans are lost, the loop stops and the previous map is returned
    unchanged (a map rebuilt from a broken track would be worse).

    Parameters
    ----------
    linemap : LineMap
        The starting map.
    make_pipeline : callable
        ``make_pipeline(linemap) -> Pipeline``.
    events : sequence of OdometryEvent / ScanEvent
        The raw log, in memory (run once per iteration).
    scan_lines : list of ObservedLines
        Lines of each ScanEvent of ``events``, in order.
    initial_pose : array_like, shape (3,)
        Map pose at the first scan.
    min_translation, min_rotation : float
        Keyframe spacing of the scans used for mapping (metres, radians).
    on_iteration : callable, optional
        ``on_iteration(step)`` with the :class:`RefineStep` of each iteration.
    initial_cov : array_like, shape (3, 3), optional
        Covariance of ``initial_pose``.
    max_lost : float
        Largest lost fraction of the scans a map is rebuilt from, in ``[0, 1]``.

    Returns
    -------
    linemap : LineMap
    localized : Localized
        The last localization.
    steps : list of RefineStep
    """
    stamps = np.array([ev.t for ev in events if isinstance(ev, ScanEvent)])
    loc, steps = None, []
    for i in range(iterations):
        loc = localize(make_pipeline(linemap), events, initial_pose, initial_cov)
        lost = float(loc.lost.mean()) if loc.lost.size else 1.0
        kept, stop = 0, lost > max_lost
        if not stop:
            linemap, kept = _rebuild(linemap, loc, stamps, scan_lines, params, offset,
                                     min_translation, min_rotation, meta)
        steps.append(RefineStep(i, loc, linemap, lost, kept, stop))
        if on_iteration is not None:
            on_iteration(steps[-1])
        if stop:
            break
    return linemap, loc, steps


def _rebuild(previous, loc, stamps, scan_lines, params, offset, min_translation, min_rotation,
             meta):
    """The map of the tracked scans (keyframes), plus the previous faces it lacks."""
    from lfcs.linemap import LineMap
    from lfcs.localization.mapbuild.merge import faces_not_in

    index = np.searchsorted(stamps, loc.t)
    good = np.flatnonzero(~loc.lost)
    kf = good[keyframes(loc.poses[good], min_translation, min_rotation)]
    rebuilt = build_line_map(((loc.t[k], scan_lines[index[k]], loc.poses[k]) for k in kf),
                             params, offset, meta=meta)
    if not loc.lost.any():
        return rebuilt, 0
    missing = faces_not_in(previous, rebuilt, params or MapBuildParams())
    if not missing.any():
        return rebuilt, 0
    return LineMap.concatenate([rebuilt, previous.select(missing)], meta=rebuilt.meta), \
        int(missing.sum())
