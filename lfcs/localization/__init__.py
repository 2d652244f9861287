"""The EKF on oriented lines: predict with odometry, correct with matched lines.

:mod:`.motion` (odometry models: :mod:`.motion.diffdrive`, :mod:`.motion.odometry`;
:mod:`.motion.fit` fits one to a log with known poses), :mod:`.ekf` (Joseph-form
updates on the linear (rho, alpha) model, Eqs. 6-8) -> :mod:`.matching` (data
association: :mod:`.matching.nearest`, joint compatibility :mod:`.matching.jcbb`)
-> :mod:`.monitor` (lost-track test) -> :mod:`.recovery` (widening, then global
re-localization: :mod:`.recovery.recover`, :mod:`.recovery.relocalize`) ->
:mod:`.pipeline` (the per-scan loop, :mod:`.records`, :mod:`.timing` for the
laser-odometry offset) configured by :mod:`.config`; beside it: :mod:`.mapbuild`
(line maps from logs with known poses: :mod:`.mapbuild.build`, the refine loop
:mod:`.mapbuild.logmap`, matching logs by time or ranges :mod:`.mapbuild.posematch`),
:mod:`.evaluation` (the Freiburg relation metric, ATE, RPE), :mod:`.se2` (pose
algebra).  Ray-cast scans of a map for tests and examples are in
:mod:`lfcs.simulation.simple`.

May import: the shared primitives, :mod:`lfcs.scans`, :mod:`lfcs.kernels`,
and :mod:`lfcs.io` only where a file is the input (the config file).  Never
:mod:`lfcs.cli`, the plugin layer (:mod:`lfcs.plugins`) or pluggy.
"""
