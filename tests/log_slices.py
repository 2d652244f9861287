"""Real-log slices for recovery tests: a stretch of the raw Intel log and a line map of it.

The map is a quick one made here (extract each SLAM-corrected scan of the
stretch at its stored pose, merge collinear observations); the raw slice
starts at the raw scan whose ranges equal the first corrected scan's, from
that scan's corrected pose (data README).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from lfcs.geometry import lines_from_frame, project_on_line, transform_points, wrap_angle
from lfcs.io.logs.carmen import iter_carmen
from lfcs.linemap import LineMap
from lfcs.scans.scan import OdometryEvent, ScanEvent

CORRECTED_OFFSET = 976052857.337     # intel: corrected-log time + this = raw-log time


def corrected_scans(path, t_end):
    """``(raw time, pose, scan)`` of the corrected scans up to raw time ``t_end``."""
    out = []
    for ev in iter_carmen(path):
        if isinstance(ev, ScanEvent):
            if ev.t + CORRECTED_OFFSET > t_end:
                break
            out.append((ev.t + CORRECTED_OFFSET, np.array(ev.odom_pose, float), ev.scan))
    return out


def raw_slice(path, first_scan, n_scans):
    """Events of the raw log from the scan with ``first_scan``'s ranges, ``n_scans`` scans."""
    events, count = [], 0
    for ev in iter_carmen(path):
        if not events:
            if isinstance(ev, ScanEvent) and np.array_equal(ev.scan.ranges, first_scan.ranges):
                events.append(ev)
                count = 1
            continue
        if isinstance(ev, ScanEvent):
            if count == n_scans:
                break
            count += 1
        events.append(ev)
    return events


def quick_map(scans, extractor, min_scans=3):
    """Merge the placed lines of ``(t, pose, scan)`` into one face per wall (greedy)."""
    cap = 4096
    rho, alpha, lo, hi, w = (np.zeros(cap) for _ in range(5))
    n = np.zeros(cap, int)
    m = 0
    for _, pose, scan in scans:
        obs = extractor.extract(scan)
        r, a = lines_from_frame(obs.rho, obs.alpha, pose)
        s, e = transform_points(obs.start, pose), transform_points(obs.end, pose)
        for k in np.argsort(-obs.lengths):
            u = project_on_line(np.stack([s[k], e[k]]), r[k], a[k])
            hit = np.flatnonzero((np.abs(wrap_angle(alpha[:m] - a[k])) < 0.07)
                                 & (np.abs(rho[:m] - r[k]) < 0.12)
                                 & (np.maximum(u.min(), lo[:m]) - np.minimum(u.max(), hi[:m]) < 0.4))
            wk = obs.lengths[k]
            if hit.size:
                c = hit[0]
                rho[c] = (rho[c] * w[c] + r[k] * wk) / (w[c] + wk)
                alpha[c] = alpha[c] + wrap_angle(a[k] - alpha[c]) * wk / (w[c] + wk)
                lo[c], hi[c] = min(lo[c], u.min()), max(hi[c], u.max())
                n[c], w[c] = n[c] + 1, w[c] + wk
            elif m < cap:
                rho[m], alpha[m], lo[m], hi[m], n[m], w[m] = r[k], a[k], u.min(), u.max(), 1, wk
                m += 1
    keep = (n[:m] >= min_scans) & (hi[:m] - lo[:m] >= 0.4)
    a, r, lo, hi = alpha[:m][keep], rho[:m][keep], lo[:m][keep], hi[:m][keep]
    un, vn = np.stack([np.cos(a), np.sin(a)], 1), np.stack([-np.sin(a), np.cos(a)], 1)
    start = r[:, None] * un + lo[:, None] * vn
    end = r[:, None] * un + hi[:, None] * vn
    cov = np.tile(np.diag([0.02 ** 2, np.radians(0.5) ** 2]), (len(a), 1, 1))
    return LineMap.from_faces(start, end, -un, covariance=cov)


def compose(a, b):
    """Rigid pose ``a (+) b``."""
    c, s = np.cos(a[2]), np.sin(a[2])
    return np.array([a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1],
                     wrap_angle(a[2] + b[2])])


def invert(a):
    """Rigid pose ``(-) a``."""
    c, s = np.cos(a[2]), np.sin(a[2])
    return np.array([-c * a[0] - s * a[1], s * a[0] - c * a[1], -a[2]])


def odometry_poses(ev):
    return ev.pose if isinstance(ev, OdometryEvent) else ev.odom_pose


def with_odometry(ev, pose):
    pose = tuple(float(v) for v in pose)
    if isinstance(ev, OdometryEvent):
        return dataclasses.replace(ev, pose=pose)
    return dataclasses.replace(ev, odom_pose=pose)


def distort_odometry(events, t0, t1, change):
    """Odometry re-integrated with ``change(increment) -> increment`` for ``t0 <= t < t1``.

    Increments are rigid ``prev^-1 (+) pose`` between consecutive odometry
    poses (messages and the poses attached to scans, in log order).
    """
    out, prev_raw, prev_new = [], None, None
    for ev in events:
        raw = odometry_poses(ev)
        if raw is None:
            out.append(ev)
            continue
        raw = np.array(raw, float)
        if prev_raw is None:
            new = raw
        else:
            inc = compose(invert(prev_raw), raw)
            new = compose(prev_new, change(inc) if t0 <= ev.t < t1 else inc)
        out.append(with_odometry(ev, new))
        prev_raw, prev_new = raw, new
    return out


def kidnap(events, t, jump):
    """Odometry jumping by ``jump`` (robot frame) once, at the first pose at or after ``t``."""
    done = []

    def once(inc):
        if done:
            return inc
        done.append(True)
        return compose(inc, jump)

    return distort_odometry(events, t, math.inf, once)


def bag_slice(src, dst, t0, n):
    """Copy a ROS 1 bag's messages from ``t0`` (seconds) up to its ``n``-th scan, unchanged;
    returns the time of the first scan left out (inf: the bag ended first)."""
    from rosbags.rosbag1 import Reader, Writer

    with Reader(src) as r, Writer(dst) as w:
        conns = {c.id: w.add_connection(c.topic, c.msgtype, msgdef=c.msgdef.data,
                                        md5sum=c.digest) for c in r.connections}
        count = 0
        for c, ns, raw in r.messages():
            if ns * 1e-9 < t0 - 1e-4:
                continue
            if c.topic == "/scan":
                if count == n:
                    return ns * 1e-9
                count += 1
            w.write(conns[c.id], ns, raw)
    return math.inf
