"""Logs of scans at known poses, shared by ``lfcs build-map`` and ``lfcs fit-motion``.

:func:`read_scans` reads a whole log with the configured reader;
:func:`scan_poses` gives each scan its pose: the one stored with it (a
corrected CARMEN log), or one from ``--poses`` (a trajectory CSV or another
log of the same scans) paired by time or by identical ranges.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["read_scans", "scan_poses", "pair_poses", "stored_poses"]


def stored_poses(scans) -> np.ndarray:
    """The pose (N, 3) each scan event carries, NaN rows where it has none."""
    return np.array([ev.odom_pose if ev.odom_pose is not None else (np.nan,) * 3
                     for ev in scans], float).reshape(-1, 3)



def read_scans(state, config, path, source):
    """``(events, scan_events)`` of a log, in memory."""
    from lfcs.errors import InputError
    from lfcs.localization.config import open_log
    from lfcs.scans.scan import ScanEvent

    if not Path(path).is_file():
        raise InputError(path, "no such file" if not Path(path).exists() else "not a file")
    events = list(open_log(config, state.registries, path, source=source))
    scans = [ev for ev in events if isinstance(ev, ScanEvent)]
    if not scans:
        raise InputError(path, "the log has no scans")
    return events, scans


def _pose_table(state, config, path, source):
    """``(t, poses, keys)`` of a poses source: trajectory CSV or a log."""
    from lfcs.io.trajectories.trajectory import read_trajectory, tracked_rows
    from lfcs.io.trajectories.truth import pose_columns
    from lfcs.localization.mapbuild.posematch import ranges_key

    if str(path).endswith(".csv"):
        tr = read_trajectory(path)
        t, poses = pose_columns(tr, path)  # finite, in range, sorted (matching needs it)
        keep = tracked_rows(tr)            # never a lost or unconfirmed pose
        return t[keep], poses[keep], None
    _, scans = read_scans(state, config, path, source)
    poses = stored_poses(scans)
    return (np.array([ev.t for ev in scans]), poses,
            [ranges_key(ev.scan.ranges) for ev in scans])


def scan_poses(state, config, scans, poses_path, match, offset, tolerance, source):
    """Robot pose (N, 3) of each scan (NaN rows: none), from ``poses_path`` or the scans."""
    return pair_poses(state, config, scans, poses_path, match, offset, tolerance, source)[0]


def pair_poses(state, config, scans, poses_path, match, offset, tolerance, source):
    """``(poses (N, 3), how)``: :func:`scan_poses` and a sentence saying how they paired.

    ``match="auto"``: a trajectory CSV pairs by time; another log by time and by
    identical ranges, whichever pairs more scans (by time on a tie): a corrected log
    on another clock than LOG's still pairs, scan for scan.
    """
    from lfcs.errors import InputError
    from lfcs.localization.mapbuild.posematch import match_by_ranges, match_by_time, ranges_key

    if poses_path is None:
        poses = stored_poses(scans)
        n = int(np.isfinite(poses).all(axis=1).sum())
        return poses, f"poses stored with the scans ({n} of {len(scans)} scans)"
    t, poses, keys = _pose_table(state, config, poses_path, source)
    if match == "ranges" and keys is None:
        raise InputError(poses_path, "--match ranges needs a log, not a trajectory CSV")
    by = {}
    if match in ("time", "auto"):
        by["time"] = match_by_time([ev.t for ev in scans], t, offset, tolerance, unique=True)
    if match in ("ranges", "auto") and keys is not None:
        by["identical ranges"] = match_by_ranges([ranges_key(ev.scan.ranges) for ev in scans],
                                                 keys)
    name = max(by, key=lambda k: (int((by[k] >= 0).sum()), k == "time"))
    idx = by[name]
    out = np.full((len(scans), 3), np.nan)
    out[idx >= 0] = poses[idx[idx >= 0]]
    if not np.isfinite(out).all(axis=1).any():
        raise InputError(poses_path, "no pose matches a scan of the log (check --match, "
                                     "--poses-offset)")
    n = int((idx >= 0).sum())
    how = f"{n} of {len(scans)} scans paired with {Path(poses_path).name} by {name}"
    if name == "time":
        how += f" (offset {offset:g} s, tolerance {tolerance:g} s)"
    return out, how
