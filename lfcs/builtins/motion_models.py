"""Built-in plugin ``lfcs-motion-models``: ``diff-drive``."""

from __future__ import annotations

from lfcs.hookspecs import hookimpl


@hookimpl
def lfcs_register_motion_models(registry):
    from lfcs.localization.motion import DiffDriveModel, DiffDriveParams

    registry.register("diff-drive", DiffDriveModel, params=DiffDriveParams,
                      description="Differential-drive odometry model with noise growing with "
                                  "the motion.")
