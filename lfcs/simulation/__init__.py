"""The crowded-building simulator (pure numerics): a world from a line map with
clutter and people whose cross-section depends on the scanning height, a robot
with drifting odometry and lasers, and compiled ray casting.

Modules: :mod:`.world` (map + clutter + free space), :mod:`.navigation`
(the walk geometry: obstacle buckets, distance field, entrances),
:mod:`.people` (the crowd, compiled step), :mod:`.raycast` (segments and
circles, numba kernel and numpy reference), :mod:`.scanner` (many scans per
compiled call), :mod:`.stream` (a long run streamed in chunks), :mod:`.robot`
(route, odometry, scans), :mod:`.paper_rooms` (the paper's Fig. 7 rooms and
corridors); :mod:`.simple` (a small pure simulator with known truth, for tests
and examples: ray-cast scans of a map, waypoint drives, drifting odometry).
"""

__all__: list[str] = []
