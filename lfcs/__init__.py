"""lfcs: Low Frequency Cross-Section map tooling and EKF line localization.

Implements Mastrogiovanni, Sgorbissa and Zaccaria, "How the location of the
range sensor affects EKF-based localization": floor plans become oriented
line maps with covariances and height intervals; scans become ML lines; an
EKF localizes with the linear ``(rho, alpha)`` model; an audit tells where,
and at which laser height, the pose is observable.
"""

__version__ = "0.1.0"

from lfcs.errors import (ConfigError, GeometryError, InputError, LfcsError, PluginError,
                         UnknownComponentError)
from lfcs.features import ObservedLines
from lfcs.linemap import LineMap
from lfcs.mapping.plan import Plan
from lfcs.scans.scan import LaserScan

__all__ = [
    "__version__",
    "LineMap", "Plan", "LaserScan", "ObservedLines",
    "LfcsError", "InputError", "ConfigError", "UnknownComponentError", "PluginError",
    "GeometryError", "localize",
]


def __getattr__(name):
    # lfcs.localize is imported on first use: ``import lfcs`` stays free of pluggy and the EKF
    if name == "localize":
        from lfcs.facade import localize

        return localize
    raise AttributeError(f"module 'lfcs' has no attribute {name!r}")
