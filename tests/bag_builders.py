"""Test-side name of :mod:`lfcs.testing.bags` (ROS 2 bags with chosen LaserScan fields)."""

from lfcs.testing.bags import scan_bag  # noqa: F401
