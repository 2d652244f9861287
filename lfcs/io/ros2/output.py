"""What the localization node publishes: ``/lfcs/pose``, ``/tf`` map -> odom, ``/map``, ``/lfcs/status``.

As nav2's AMCL does: the correction ``map -> odom`` (estimate (+) odometry⁻¹)
on ``/tf``, stamped ``transform_tolerance`` seconds after the scan so that
transform lookups at the current time succeed until the next scan; the pose
in ``map`` with its 6x6 covariance on ``/lfcs/pose`` stamped with the scan's
own stamp; the map as an occupancy grid at the laser height on ``/map``
(transient local: a late joiner gets it); one JSON status per scan on
``/lfcs/status``.
"""

from __future__ import annotations

import math

from lfcs.io.ros2 import convert, dds, msgs
from lfcs.localization.se2 import compose_pose, invert_pose

__all__ = ["LocalizerOutput", "status_document"]


def status_document(est, counts: dict, extra: dict | None = None) -> dict:
    """The ``/lfcs/status`` JSON object of one estimate (finite numbers only)."""
    dof = 2 * est.n_matched
    nis = float(est.nis) if math.isfinite(est.nis) else None
    detail = est.detail
    coverage = detail.coverage() if detail is not None else None
    doc = {"stamp": float(est.t), "state": "lost" if est.lost else "tracking",
           "extracted": int(est.n_extracted), "matched": int(est.n_matched),
           "used": int(est.n_used), "nis": nis,
           "nis_per_dof": (nis / dof) if dof and nis is not None else None,
           "coverage": coverage, **counts}
    if extra:
        doc.update(extra)
    return doc


class LocalizerOutput:
    """The node's writers.

    Parameters
    ----------
    participant : lfcs.io.ros2.dds.Participant
    names : dict
        ``pose``, ``tf``, ``map_topic``, ``status`` topics; ``map``, ``odom_frame``,
        ``base_frame`` frames.
    transform_tolerance : float
        Seconds added to the scan stamp of ``map -> odom`` (AMCL's parameter).
    """

    def __init__(self, participant, names, *, transform_tolerance: float = 0.1):
        p = participant
        self.names, self.tolerance = names, float(transform_tolerance)
        self.pose_writer = p.writer(names["/lfcs/pose"], msgs.PoseWithCovarianceStamped, dds.DEFAULT)
        self.tf_writer = p.writer(names["/tf"], msgs.TFMessage, dds.TF)
        self.map_writer = p.writer(names["/map"], msgs.OccupancyGrid, dds.LATCHED)
        self.status_writer = p.writer(names["/lfcs/status"], msgs.String, dds.DEFAULT)

    def publish_map(self, grid) -> None:
        """The occupancy grid, once (latched)."""
        self.map_writer.write(convert.grid_msg(grid, self.names["map"]))

    def publish(self, est, status: dict) -> None:
        """Pose first (what a client waits for), then ``map -> odom``, then the status."""
        self.pose_writer.write(convert.pose_stamped(est, self.names["map"]))
        odom = est.detail.odometry if est.detail is not None else None
        if odom is not None:
            correction = compose_pose((est.x, est.y, est.theta), invert_pose(odom))
            tf = convert.transform(est.t + self.tolerance, self.names["map"],
                                   self.names["odom"], correction)
            self.tf_writer.write(convert.tf_message(tf))
        self.status_writer.write(convert.status_msg(status))
