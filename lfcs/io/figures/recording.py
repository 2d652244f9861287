"""A picture of one moment of an MCAP recording (``lfcs run --mcap``), drawn from its read-back.

What a Foxglove 3D panel shows at that time -- the map, the scan, the extracted
lines with their 2σ bands, the matched pairs, the estimate with its 2σ ellipse,
odometry and truth -- and what a Plot panel of ``/stats`` shows, everything taken
from the file's messages (:mod:`lfcs.io.recording.mcap_reader`), the laser-frame ones placed
through the recorded ``/tf`` and ``/tf_static`` transforms.
"""

from __future__ import annotations

import math

import numpy as np

from lfcs.geometry import transform_points
from lfcs.io.figures import pyplot, save_figure
from lfcs.localization.se2 import compose_pose

__all__ = ["recording_frame", "write_recording_png"]

_ONCE = ["/map", "/tf_static", "/estimate/path", "/odometry/path", "/truth/path"]
_FRAME = ["/tf", "/scan", "/lines", "/matches", "/estimate/covariance", "/estimate",
          "/odometry", "/truth"]


def _pose(p):
    """``(x, y, theta)`` of a ``foxglove.Pose`` (rotation about z)."""
    return (p.position.x, p.position.y, 2 * math.atan2(p.orientation.z, p.orientation.w))


def _transform(tf):
    return (tf.translation.x, tf.translation.y, 2 * math.atan2(tf.rotation.z, tf.rotation.w))


def _place(xy, pose):
    return transform_points(xy, pose) if len(xy) else np.zeros((0, 2))


def _points(prim):
    return np.array([(p.x, p.y) for p in prim.points]).reshape(-1, 2)


def recording_frame(path, index: int) -> dict:
    """The messages of scan ``index`` of a recording and what it holds once.

    Returns a dict: ``t`` (s), ``laser`` (its pose in the map), ``map``,
    ``scan`` (points, map frame), ``segments``, ``bands`` (triangles, map
    frame), ``accepted``, ``rejected`` (map faces and links), ``ellipse``,
    ``estimate``, ``odometry``, ``truth`` (poses or ``None``), ``paths`` and
    ``stats`` (the ``/stats`` series: arrays ``t, matched, nis_per_dof``).
    """
    from lfcs.io.recording.mcap_reader import read_recording

    once = {topic: msg for topic, _, msg in read_recording(path, topics=_ONCE)}
    stats = [(ns, m) for _, ns, m in read_recording(path, topics=["/stats"])]
    ns = stats[index][0]
    got = {topic: msg for topic, _, msg in read_recording(path, topics=_FRAME, start_time=ns,
                                                           end_time=ns + 1)}
    (static,) = once["/tf_static"].transforms
    mo, ob = (_transform(tf) for tf in got["/tf"].transforms)
    laser = compose_pose(compose_pose(mo, ob), _transform(static))
    scan = got["/scan"]
    r = np.array(scan.ranges)
    ang = np.linspace(scan.start_angle, scan.end_angle, len(r))
    ok = np.isfinite(r)
    lines = got["/lines"].entities[0]
    out = {"t": ns * 1e-9, "laser": laser,
           "map": _points(once["/map"].entities[0].lines[0]),
           "scan": _place(np.stack([r[ok] * np.cos(ang[ok]), r[ok] * np.sin(ang[ok])], 1), laser),
           "segments": _place(_points(lines.lines[0]), laser) if lines.lines else np.zeros((0, 2)),
           "bands": np.zeros((0, 3, 2)), "accepted": np.zeros((0, 2)), "rejected": np.zeros((0, 2))}
    if lines.triangles:
        tri = lines.triangles[0]
        out["bands"] = _place(_points(tri), laser)[np.array(tri.indices)].reshape(-1, 3, 2)
    for prim in got["/matches"].entities[0].lines:
        out["accepted" if prim.color.g > prim.color.r else "rejected"] = _points(prim)
    out["ellipse"] = _points(got["/estimate/covariance"].entities[0].lines[0])
    for topic in ("estimate", "odometry", "truth"):
        msg = got.get(f"/{topic}")
        out[topic] = None if msg is None else _pose(msg.pose)
    out["paths"] = {topic.split("/")[1]: np.array([_pose(p) for p in once[topic].poses])
                    for topic in _ONCE[2:] if topic in once}
    out["stats"] = {"t": np.array([n for n, _ in stats]) * 1e-9,
                    "matched": np.array([m["matched"] for _, m in stats]),
                    "nis_per_dof": np.array([m["nis_per_dof"] for _, m in stats])}
    return out


def _draw_scene(ax, f):
    from matplotlib.collections import LineCollection, PolyCollection

    ax.add_collection(LineCollection(f["map"].reshape(-1, 2, 2), colors="0.6", lw=1.0,
                                     label="/map"))
    ax.add_collection(PolyCollection(f["bands"], facecolors="orange", alpha=0.5, lw=0))
    ax.plot(*f["scan"].T, ".", ms=1.5, color="black", label="/scan")
    ax.add_collection(LineCollection(f["segments"].reshape(-1, 2, 2), colors="darkorange",
                                     lw=2.0, label="/lines (2σ bands ×1)"))
    for key, colour in (("accepted", "tab:green"), ("rejected", "tab:red")):
        if len(f[key]):
            ax.add_collection(LineCollection(f[key].reshape(-1, 2, 2), colors=colour, lw=2.5,
                                             alpha=0.7, label=f"/matches ({key})"))
    for name, colour, lw in (("truth", "0.75", 4.0), ("odometry", "tab:brown", 0.8),
                             ("estimate", "tab:blue", 0.8)):
        path = f["paths"].get(name)
        if path is not None and len(path):
            ax.plot(path[:, 0], path[:, 1], color=colour, lw=lw, label=f"/{name}/path",
                    zorder=0.5 if name == "truth" else 2)
    x, y, th = f["estimate"]
    ax.annotate("", (x + 0.6 * math.cos(th), y + 0.6 * math.sin(th)), (x, y),
                arrowprops={"arrowstyle": "->", "color": "tab:blue", "lw": 1.5})
    ax.set_aspect("equal")
    ax.autoscale()
    ax.set_xlabel("x (m, frame map)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize=7, ncol=4)


def _draw_pose(ax, f):
    e = f["estimate"]
    ax.plot(*(f["ellipse"] - e[:2]).T * 1e3, color="tab:blue", label="2σ ellipse")
    ax.plot(0, 0, "+", color="tab:blue", ms=10, label="/estimate")
    for name, marker in (("truth", "x"), ("odometry", "s")):
        p = f[name]
        if p is not None and math.hypot(p[0] - e[0], p[1] - e[1]) < 0.2:
            ax.plot((p[0] - e[0]) * 1e3, (p[1] - e[1]) * 1e3, marker, color="black",
                    label=f"/{name}")
    ax.set_aspect("equal")
    ax.set_xlabel("mm from the estimate")
    ax.set_title("pose (zoom)", fontsize=9)
    ax.legend(fontsize=7)


def write_recording_png(png_path, mcap_path, index: int) -> dict:
    """Draw scan ``index`` of a recording (scene, pose zoom, ``/stats`` over time); returns
    :func:`recording_frame`'s dict."""
    f = recording_frame(mcap_path, index)
    plt = pyplot()
    fig = plt.figure(figsize=(11, 6), dpi=90)
    try:
        grid = fig.add_gridspec(2, 2, width_ratios=[2.2, 1])
        ax = fig.add_subplot(grid[:, 0])
        _draw_scene(ax, f)
        ax.set_title(f"read back from the MCAP at t = {f['t']:.2f} s (scan {index})", fontsize=10)
        _draw_pose(fig.add_subplot(grid[0, 1]), f)
        ax2 = fig.add_subplot(grid[1, 1])
        s = f["stats"]
        ax2.plot(s["t"], s["matched"], lw=0.8, label="/stats.matched")
        ax2.plot(s["t"], s["nis_per_dof"], lw=0.8, label="/stats.nis_per_dof")
        ax2.axvline(f["t"], color="black", lw=0.6)
        ax2.set_xlabel("t (s)")
        ax2.legend(fontsize=7)
        ax2.set_title("plot of /stats", fontsize=9)
        fig.tight_layout()
    finally:
        save_figure(fig, png_path, metadata=True)
    return f
