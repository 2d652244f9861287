"""The crowded-building simulator (pure numerics): a world from a line map with
clutter and people whose cross-section depends on the scanning height, a robot
with drifting odometry and lasers, and compiled ray casting.

Modules: :mod:`.world` (map + clutter + free space), :mod:`.people` (the
crowd), :mod:`.raycast` (segments and circles, numba kernel and numpy
reference), :mod:`.robot` (route, odometry, scans), :mod:`.rooms` (the
paper's Fig. 7 rooms and corridors).
"""

__all__: list[str] = []
