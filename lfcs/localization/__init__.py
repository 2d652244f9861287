"""The EKF on oriented lines: predict with odometry, correct with matched lines.

:mod:`.motion` (odometry model) and :mod:`.ekf` (Joseph-form updates on the
linear (rho, alpha) model, Eqs. 6-8) -> :mod:`.matching` (data association)
-> :mod:`.monitor` (lost-track test) -> :mod:`.pipeline` (the per-scan loop)
configured by :mod:`.config` (the pipeline config file's model);
:mod:`.simulate` ray-casts scans of a map for tests and examples.

May import: the shared primitives, :mod:`lfcs.scans`, :mod:`lfcs.kernels`,
and :mod:`lfcs.io` only where a file is the input (the config file).  Never
:mod:`lfcs.cli`, :mod:`lfcs.builtins` or pluggy.
"""
