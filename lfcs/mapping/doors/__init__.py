"""Doors in a floor plan (pure): their symbols found and left out, their doorways opened.

* :mod:`.symbols`: door swings with their leaves, door blocks, layers of role
  ``doors``; each door's closed leaf (hinge -> far jamb, metres);
  :func:`~lfcs.mapping.doors.symbols.apply_doors`, what the plan readers call;
* :mod:`.doorways`: the wall lines drawn through a doorway found, cut over
  its opening.

The names of both are importable from here (``from lfcs.mapping.doors import
apply_doors``).
"""

from lfcs.mapping.doors.doorways import (ON_LINE, PARALLEL_DEG, WALL_OFFSET, cut_segments,
                                         doorway_cuts, open_doorways)
from lfcs.mapping.doors.symbols import (CLOSED_DOOR_Z, JAMB_TOL, LEAF_COS, LEAF_TOL,
                                        MAX_SYMBOL_EXTENT, SWEEP, DoorSwings, apply_doors,
                                        closed_leaves, door_swings, door_symbols)

__all__ = ["DoorSwings", "door_swings", "door_symbols", "closed_leaves", "apply_doors", "SWEEP",
           "LEAF_TOL", "LEAF_COS", "JAMB_TOL", "MAX_SYMBOL_EXTENT", "CLOSED_DOOR_Z",
           "doorway_cuts", "cut_segments", "open_doorways", "WALL_OFFSET", "PARALLEL_DEG",
           "ON_LINE"]
