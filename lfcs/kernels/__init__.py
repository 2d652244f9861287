"""Compiled inner loops (numba kernels) of the numeric core.

Every ``@njit`` function of lfcs lives in this package, so that importing
:mod:`lfcs` (and loading the plugin registries, ``lfcs --help``, ``lfcs
plugins``) never imports numba: the public modules (:mod:`lfcs.localization.ekf`,
:mod:`lfcs.localization.matching`, :mod:`lfcs.localization.motion`, :mod:`lfcs.scans.extract`) import their
kernel module on the first call that needs it.  This ``__init__`` imports
nothing.

Modules
-------
angles
    :func:`~lfcs.kernels.angles.wrap_angle`, the compiled twin of
    :func:`lfcs.geometry.wrap_angle` and the only angle wrap of the kernels.
ekf
    ``sequential_kernel``: sequential Joseph-form line updates behind
    :func:`lfcs.localization.ekf.update_indexed`.
matching
    ``match_kernel``: grid-indexed Mahalanobis nearest neighbour behind
    :meth:`lfcs.localization.matching.MahalanobisMatcher.match`.
motion
    ``predict_kernel``: odometry prediction behind
    :meth:`lfcs.localization.motion.DiffDriveModel.predict`.
segmentation
    ``extract_kernel``: split-and-merge behind :func:`lfcs.scans.extract.extract_lines`.

Each kernel is tested against its numpy reference (``tests/test_ekf.py``,
``tests/test_matching.py``, ``tests/test_motion.py``, ``tests/test_extract.py``,
``tests/test_kernels.py``).

Kernels are compiled with ``cache=True``.  numba's cache of a kernel is keyed
on its own source file only: after editing :mod:`lfcs.kernels.angles`, delete
``lfcs/kernels/__pycache__/*.nbi`` so the kernels that call it are recompiled.
"""
