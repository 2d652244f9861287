"""Built-in plugin: motion models (registered through the lfcs hooks)."""

from __future__ import annotations

from lfcs.hookspecs import hookimpl


def make_diff_drive(params):
    """Differential-drive odometry model with noise growing with the motion."""
    from lfcs.motion import DiffDriveModel

    return DiffDriveModel(params)


def make_odometry(params):
    """Odometry model with variance linear in distance and angle (scan-rate independent)."""
    from lfcs.localization.odometry_model import OdometryModel

    return OdometryModel(params)


@hookimpl
def lfcs_register_motion_models(registry):
    from lfcs.localization.odometry_model import OdometryParams
    from lfcs.motion import DiffDriveParams

    registry.register("diff-drive", make_diff_drive, params=DiffDriveParams)
    registry.register("odometry", make_odometry, params=OdometryParams)
