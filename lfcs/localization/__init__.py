"""The EKF on oriented lines: predict with odometry, correct with matched lines.

:mod:`.motion` and :mod:`.odometry_model` (odometry models; :mod:`.motionfit`
fits one to a log with known poses), :mod:`.ekf` (Joseph-form updates on the
linear (rho, alpha) model, Eqs. 6-8) -> :mod:`.matching` (data association)
and :mod:`.jcbb` (joint compatibility)
-> :mod:`.monitor` (lost-track test) -> :mod:`.recovery` (widening, then global
re-localization, :mod:`.relocalize`) -> :mod:`.pipeline` (the per-scan loop, :mod:`.records`,
:mod:`.timing` for the laser-odometry offset) configured by :mod:`.config`;
beside it: :mod:`.mapbuild` and :mod:`.logmap` (line maps from logs with known
poses), :mod:`.evaluation` (the Freiburg relation metric, ATE, RPE),
:mod:`.se2` and :mod:`.posematch` (pose algebra, matching logs by time or
ranges), :mod:`.simulate` (ray-cast scans of a map for tests and examples).

May import: the shared primitives, :mod:`lfcs.scans`, :mod:`lfcs.kernels`,
and :mod:`lfcs.io` only where a file is the input (the config file).  Never
:mod:`lfcs.cli`, :mod:`lfcs.builtins` or pluggy.
"""
