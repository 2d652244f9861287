"""Built-in plugin: motion models (registered through the lfcs hooks)."""

from __future__ import annotations

from lfcs.hookspecs import hookimpl


def make_diff_drive(params):
    """Differential-drive odometry model with noise growing with the motion."""
    from lfcs.motion import DiffDriveModel

    return DiffDriveModel(params)


@hookimpl
def lfcs_register_motion_models(registry):
    from lfcs.motion import DiffDriveParams

    registry.register("diff-drive", make_diff_drive, params=DiffDriveParams)
