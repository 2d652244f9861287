"""Built-in plugin ``lfcs-motion-models``: ``odometry`` (the default) and ``diff-drive``."""

from __future__ import annotations

from lfcs.plugins.hookspecs import hookimpl


@hookimpl
def lfcs_register_motion_models(registry):
    from lfcs.localization.motion.diffdrive import DiffDriveModel, DiffDriveParams
    from lfcs.localization.motion.odometry import OdometryModel, OdometryParams

    registry.register("diff-drive", DiffDriveModel, params=DiffDriveParams,
                      description="Differential-drive odometry model with noise growing with "
                                  "the motion.")
    registry.register("odometry", OdometryModel, params=OdometryParams,
                      description="Odometry model with variance linear in distance and angle "
                                  "(scan-rate independent).")
