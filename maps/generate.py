"""Generate the bundled sample plans (deterministically): ``python maps/generate.py``.

Writes, next to this script:

``office.dxf``
    A 20 x 12 m office floor in metres (``$INSUNITS`` = 6): outer walls drawn
    as double lines (a closed 0.3 m thick ring), a 2 m east-west corridor
    with double-line walls and door openings, rooms, door leaves (layer
    ``doors``), four column circles (``columns``), a glass wall with a
    door gap (``glass``), desks as rotated block references (``furniture``),
    a partition drawn as a single line, and room names (``text``, skipped).
``office-layers.toml``
    The layer config for it: walls and columns 0-3 m, doors 0-2.1 m,
    furniture 0-0.75 m, glass 0-3 m and transparent, text excluded.
``office-segments.json``
    A small plan in the segments JSON format, with given faces.
``office-walk.jsonl.gz``
    A simulated 5 Hz log (JSON lines) of a robot walking the corridor and into
    a room of ``office.dxf``: drifting odometry (3 % scale error, 0.02 rad/m
    heading drift) and 181-beam, 180 deg scans at the 2 m scanning height with
    the paper's noise (26 mm, 0.125 deg), ranges rounded to millimetres.
``office-walk-truth.csv``
    The true robot pose ``t,x,y,theta`` at every scan of that log.
``l-office.dxf``
    An L-shaped office floor in millimetres (``$INSUNITS`` = 4) with BS 1192
    layer names (:data:`L_LAYERS`, one of each role): 30 x 20 m, its
    north-east 14 x 10 m outdoors (inside the convex hull); 0.3 m outer walls
    with five doorways and seven windows (two panes each), 0.15 m partitions,
    a glass screen, doors as INSERTs of a block of leaf + 90 deg swing (one
    mirrored), desks and a table as blocks, room names as TEXT.  The known
    answers are the constants below: rooms, doors, windows, wall line length.
``l-office-layers.toml``
    The layer config ``lfcs layers l-office.dxf --write-config`` writes.

``tests/test_maps_generate.py`` checks that the committed files are exactly
what this script writes.
"""

from __future__ import annotations

import io
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

W, H, T = 20.0, 12.0, 0.3          # building, outer wall thickness (m)
CORRIDOR = (5.0, 7.0)              # corridor between y = 5 and y = 7
INNER = 0.15                       # interior wall thickness


def _rect(msp, x0, y0, x1, y1, layer):
    msp.add_lwpolyline([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], close=True,
                       dxfattribs={"layer": layer})


def _wall_runs(msp, y0, y1, x_from, x_to, gaps):
    """A double-line wall between y0 and y1 from x_from to x_to, with door gaps."""
    edges = [x_from] + [x for gap in gaps for x in gap] + [x_to]
    for a, b in zip(edges[::2], edges[1::2]):
        _rect(msp, a, y0, b, y1, "walls")


def _layers(doc):
    colors = {"walls": 7, "doors": 3, "columns": 5, "glass": 4, "furniture": 30, "text": 8}
    for name, color in colors.items():
        doc.layers.add(name, color=color)


def _walls(msp):
    _rect(msp, 0, 0, W, H, "walls")                      # outer line of the outer walls
    _rect(msp, T, T, W - T, H - T, "walls")              # inner line: a 0.3 m thin solid
    north = CORRIDOR[1]
    _wall_runs(msp, north, north + INNER, T, W - T, [(2.5, 3.4), (9.0, 9.9), (15.5, 16.4)])
    for x in (6.0, 13.0):                                # north rooms' partitions
        _rect(msp, x, north + INNER, x + INNER, H - T, "walls")
    south = CORRIDOR[0]
    _wall_runs(msp, south - INNER, south, T, 10.0, [(4.0, 4.9)])
    msp.add_line((10.0, T), (10.0, south), dxfattribs={"layer": "walls"})  # single-line wall
    msp.add_line((10.0, south), (14.0, south), dxfattribs={"layer": "glass"})
    msp.add_line((15.0, south), (W - T, south), dxfattribs={"layer": "glass"})


def _doors(msp):
    north = CORRIDOR[1] + INNER
    for hinge in (2.5, 9.0, 15.5):                       # leaves open into the north rooms
        msp.add_line((hinge, north), (hinge, north + 0.9), dxfattribs={"layer": "doors"})
    msp.add_line((4.0, CORRIDOR[0] - INNER), (4.0, CORRIDOR[0] - INNER - 0.9),
                 dxfattribs={"layer": "doors"})
    msp.add_arc((14.0, CORRIDOR[0]), 1.0, 270.0, 360.0, dxfattribs={"layer": "doors"})


def _furniture(doc, msp):
    desk = doc.blocks.new("DESK")
    desk.add_lwpolyline([(0, 0), (1.6, 0), (1.6, 0.8), (0, 0.8)], close=True,
                        dxfattribs={"layer": "0"})
    for x, y, angle in ((1.5, 9.5, 0.0), (8.0, 9.2, 90.0), (15.0, 9.0, 0.0),
                        (2.0, 2.0, 0.0), (5.5, 2.0, 0.0), (16.0, 2.5, 30.0)):
        msp.add_blockref("DESK", (x, y), dxfattribs={"layer": "furniture", "rotation": angle})


def _columns_and_text(msp):
    for x, y in ((3.0, 3.7), (7.0, 3.7), (12.0, 2.5), (17.5, 1.2)):
        msp.add_circle((x, y), 0.2, dxfattribs={"layer": "columns"})
    for name, (x, y) in {"OFFICE 1": (2, 11), "OFFICE 2": (8, 11), "OFFICE 3": (15, 11),
                         "OPEN SPACE": (3, 1), "MEETING": (13, 1), "CORRIDOR": (8, 6)}.items():
        msp.add_text(name, height=0.25, dxfattribs={"layer": "text", "insert": (x, y)})


def _build_office(ezdxf):
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = 6
    doc.header["$MEASUREMENT"] = 1
    _layers(doc)
    msp = doc.modelspace()
    _walls(msp)
    _doors(msp)
    _furniture(doc, msp)
    _columns_and_text(msp)
    return _dxf_bytes(doc)


def _dxf_bytes(doc) -> bytes:
    # ezdxf collects the required CLASS entries from a set: fix their order
    doc.classes.add_required_classes(doc.dxfversion)
    doc.classes.classes = dict(sorted(doc.classes.classes.items()))
    stream = io.StringIO()
    doc.write(stream)
    return stream.getvalue().encode("utf-8")


def _fixed_dxf(build) -> bytes:
    """``build(ezdxf)`` with no timestamps and no random GUIDs: identical on every run."""
    import ezdxf

    fixed = ezdxf.options.write_fixed_meta_data_for_testing
    ezdxf.options.write_fixed_meta_data_for_testing = True
    try:
        return build(ezdxf)
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = fixed


def office_dxf() -> bytes:
    """The office plan as DXF (R2010) bytes, identical on every run."""
    return _fixed_dxf(_build_office)


OFFICE_LAYERS = """\
# Layer config of maps/office.dxf (see docs/maps.md): heights in metres.
[defaults]
include = true
sigma = 0.02

[[layer]]
pattern = "walls"
z = [0.0, 3.0]

[[layer]]
pattern = "columns"
z = [0.0, 3.0]

[[layer]]
pattern = "doors"
z = [0.0, 2.1]

[[layer]]
pattern = "furniture"
z = [0.0, 0.75]

[[layer]]
pattern = "glass"
z = [0.0, 3.0]
transparent = true

[[layer]]
pattern = "text"
include = false
"""


def office_segments() -> str:
    """A small two-room plan in the segments JSON format (centimetres)."""
    seg = [
        # outer walls seen from inside only: free space on the left (counter-clockwise)
        {"start": [0, 0], "end": [800, 0], "faces": "left", "layer": "walls", "z": [0, 300]},
        {"start": [800, 0], "end": [800, 500], "faces": "left", "layer": "walls", "z": [0, 300]},
        {"start": [800, 500], "end": [0, 500], "faces": "left", "layer": "walls", "z": [0, 300]},
        {"start": [0, 500], "end": [0, 0], "faces": "left", "layer": "walls", "z": [0, 300]},
        # a partition seen from both rooms, with a door gap from y = 200 to 290
        {"start": [400, 0], "end": [400, 200], "layer": "walls", "z": [0, 300]},
        {"start": [400, 290], "end": [400, 500], "layer": "walls", "z": [0, 300]},
        # a glass pane and a desk edge
        {"start": [600, 100], "end": [600, 400], "layer": "glass", "transparent": True},
        {"start": [100, 400], "end": [260, 400], "faces": "right", "layer": "furniture",
         "z": [0, 75]},
    ]
    doc = {"$schema": "urn:lfcs:schema:segments:1", "units": "cm", "segments": seg,
           "seeds": [[200, 250], [700, 250]]}
    return json.dumps(doc, indent=2) + "\n"


# ---- the L-shaped sample plan (mm, BS 1192 layer names): maps/l-office.dxf -------------------

#: Layer of each part of ``l-office.dxf`` and the role ``lfcs layers`` must find for it.
L_LAYERS = {
    "A-210G - External Walls 4": "walls",
    "A-220G - Internal Partitions 5": "walls",
    "A-310G - Windows 4": "windows",
    "A-315G - Glazed Screens 4": "glass",
    "A-325G - Internal Doors 6": "doors",
    "A-820G - Furniture 3": "furniture",
    "I-000T - General Text 9": "annotation",
}
L_EXT, L_INT, L_GLASS, L_WIN, L_DOOR, L_FURN, L_TEXT = (
    "A-210G - External Walls 4", "A-220G - Internal Partitions 5", "A-315G - Glazed Screens 4",
    "A-310G - Windows 4", "A-325G - Internal Doors 6", "A-820G - Furniture 3",
    "I-000T - General Text 9")
#: The building's outline (metres): an L, 30 x 20 m, whose north-east 14 x 10 m is outdoors.
L_OUTLINE = ((0.0, 0.0), (30.0, 0.0), (30.0, 10.0), (16.0, 10.0), (16.0, 20.0), (0.0, 20.0))
L_WALL, L_PARTITION, L_PANE = 0.3, 0.15, 0.1   # wall, partition, glass screen thickness (m)
#: Rooms (metres): name -> (x0, y0, x1, y1), the free space inside walls and screens.
L_ROOMS = {
    "OPEN PLAN OFFICE": (0.3, 0.3, 16.0, 9.7),
    "MEETING ROOM": (16.1, 0.3, 29.7, 9.7),
    "OFFICE 1": (0.3, 9.85, 8.0, 19.7),
    "OFFICE 2": (8.15, 9.85, 15.7, 19.7),
}
#: Door swings (metres): hinge, closed end (the far jamb), INSERT rotation (deg), x-scale.
L_DOORS = (
    ((5.0, 0.3), (5.9, 0.3), 0.0, 1.0),        # entrance, south facade
    ((29.7, 6.9), (29.7, 6.0), 90.0, -1.0),    # meeting room, east facade
    ((16.0, 4.0), (16.0, 4.9), 90.0, 1.0),     # glass screen
    ((3.0, 9.85), (3.9, 9.85), 0.0, 1.0),      # office 1
    ((11.9, 9.85), (11.0, 9.85), 0.0, -1.0),   # office 2 (mirrored block)
)
L_DOOR_WIDTH = 0.9
#: Window openings in the outer walls (metres): (x0, y0, x1, y1) through the wall.
L_WINDOWS = ((2.0, 19.7, 3.5, 20.0), (10.0, 19.7, 11.5, 20.0), (10.0, 0.0, 11.5, 0.3),
             (20.0, 0.0, 21.5, 0.3), (29.7, 2.0, 30.0, 3.5), (22.0, 9.7, 23.5, 10.0),
             (15.7, 14.0, 16.0, 15.5))
#: Desks (metres): block, lower-left corner, rotation (deg).
L_DESKS = (("DESK-1600", (2.0, 2.0), 0.0), ("DESK-1600", (2.0, 5.0), 0.0),
           ("DESK-1600", (7.0, 2.0), 0.0), ("DESK-1600", (7.0, 5.0), 0.0),
           ("TABLE-3000", (20.0, 4.0), 0.0), ("DESK-1600", (2.5, 15.0), 90.0),
           ("DESK-1600", (10.0, 16.0), 0.0))
_MM = 1000.0


def _l_walls():
    """Wall solids (shapely, metres): the outer band and the partitions, openings cut out."""
    import shapely
    from shapely.geometry import Polygon, box

    outline = Polygon(L_OUTLINE)
    band = outline.difference(outline.buffer(-L_WALL, join_style="mitre"))
    partitions = [box(0.3, 9.7, 15.7, 9.7 + L_PARTITION),
                  box(8.0, 9.7 + L_PARTITION, 8.0 + L_PARTITION, 19.7)]
    cuts = shapely.union_all([box(*w) for w in L_WINDOWS] + [
        _door_gap(hinge, end, L_WALL) for hinge, end, _, _ in L_DOORS])
    inner = shapely.union_all(partitions).difference(band)
    return band.difference(cuts), inner.difference(cuts)


def _door_gap(hinge, end, depth):
    """The doorway between ``hinge`` and ``end`` (metres), ``depth`` deep both ways."""
    from shapely.geometry import LineString

    return LineString([hinge, end]).buffer(depth, cap_style="flat")


def _l_glass():
    """The glass screen between the open plan and the meeting room (shapely, metres)."""
    from shapely.geometry import box

    screen = box(16.0, 0.3, 16.0 + L_PANE, 9.7)
    return screen.difference(_door_gap((16.0, 4.0), (16.0, 4.9), L_PANE))


def l_wall_length() -> float:
    """Total length of the wall lines (metres): every one is a wall face at 2 m."""
    import shapely

    return float(shapely.union_all(_l_walls()).boundary.length)


def _rings(msp, geometry, layer):
    import shapely

    for poly in shapely.get_parts(geometry):
        for ring in [poly.exterior, *poly.interiors]:
            pts = [(round(x * _MM, 3), round(y * _MM, 3)) for x, y in ring.coords[:-1]]
            msp.add_lwpolyline(pts, close=True, dxfattribs={"layer": layer})


def _l_blocks(doc):
    door = doc.blocks.new("DOOR-900")
    w = L_DOOR_WIDTH * _MM
    door.add_lwpolyline([(0, 0), (40, 0), (40, w), (0, w)], close=True)  # the leaf, open
    door.add_arc((0, 0), w, 0.0, 90.0)                                     # its swing
    desk = doc.blocks.new("DESK-1600")
    desk.add_lwpolyline([(0, 0), (1600, 0), (1600, 800), (0, 800)], close=True)
    desk.add_circle((800, 1150), 250)                                      # the chair
    table = doc.blocks.new("TABLE-3000")
    table.add_lwpolyline([(0, 0), (3000, 0), (3000, 1200), (0, 1200)], close=True)


def _l_symbols(msp):
    for hinge, _end, rotation, xscale in L_DOORS:
        msp.add_blockref("DOOR-900", (hinge[0] * _MM, hinge[1] * _MM), dxfattribs={
            "layer": L_DOOR, "rotation": rotation, "xscale": xscale})
    for name, (x, y), rotation in L_DESKS:
        msp.add_blockref(name, (x * _MM, y * _MM), dxfattribs={"layer": L_FURN,
                                                                "rotation": rotation})
    for x0, y0, x1, y1 in L_WINDOWS:                       # two panes in each opening
        along_x = (x1 - x0) > (y1 - y0)
        for share in (1 / 3, 2 / 3):
            if along_x:
                y = (y0 + share * (y1 - y0)) * _MM
                msp.add_line((x0 * _MM, y), (x1 * _MM, y), dxfattribs={"layer": L_WIN})
            else:
                x = (x0 + share * (x1 - x0)) * _MM
                msp.add_line((x, y0 * _MM), (x, y1 * _MM), dxfattribs={"layer": L_WIN})
    for name, (x0, y0, x1, y1) in L_ROOMS.items():
        msp.add_text(name, height=300, dxfattribs={
            "layer": L_TEXT, "insert": ((x0 + x1) / 2 * _MM - 1500, (y0 + y1) / 2 * _MM)})


def _build_l_office(ezdxf):
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = 4
    doc.header["$MEASUREMENT"] = 1
    for k, name in enumerate(L_LAYERS):
        doc.layers.add(name, color=k + 1)
    msp = doc.modelspace()
    external, internal = _l_walls()
    _rings(msp, external, L_EXT)
    _rings(msp, internal, L_INT)
    _rings(msp, _l_glass(), L_GLASS)
    _l_blocks(doc)
    _l_symbols(msp)
    return _dxf_bytes(doc)


def l_office_dxf() -> bytes:
    """The L-shaped office (millimetres, BS 1192 layer names) as DXF bytes."""
    return _fixed_dxf(_build_l_office)


def l_office_layers(dxf: bytes) -> bytes:
    """The layer config ``lfcs layers --write-config`` writes for ``l-office.dxf``."""
    import tempfile

    from lfcs.cli.layers import layer_config_text
    from lfcs.io.plans.dxf_reader import DxfPlanReader

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "l-office.dxf"
        path.write_bytes(dxf)
        rows = DxfPlanReader().layer_inventory(path)["layers"]
    return layer_config_text("l-office.dxf", rows).encode("utf-8")


#: Waypoints of the simulated walk (metres): along the corridor, back, into the south-west room.
WALK = ((1.2, 6.0), (18.5, 6.0), (4.45, 6.0), (4.45, 2.5), (8.5, 2.0))
WALK_HEIGHT = 2.0                  # scanning-plane height of the simulated laser (m)


def _office_linemap(dxf: bytes):
    """``office.dxf`` converted with its layer config, as ``lfcs convert`` does."""
    import tempfile

    from lfcs.io.plans.dxf_reader import read_dxf_plan
    from lfcs.mapping.convert import plan_to_linemap
    from lfcs.mapping.layers import read_layer_config
    from lfcs.mapping.plan import PlanReadOptions

    with tempfile.TemporaryDirectory() as tmp:
        plan_path, layers_path = Path(tmp) / "office.dxf", Path(tmp) / "layers.toml"
        plan_path.write_bytes(dxf)
        layers_path.write_text(OFFICE_LAYERS, encoding="utf-8")
        options = PlanReadOptions(layer_config=read_layer_config(layers_path))
        linemap, _ = plan_to_linemap(read_dxf_plan(plan_path, options))
    return linemap


def office_walk(dxf: bytes) -> tuple[bytes, bytes]:
    """The simulated log (gzipped JSON lines) and its ground truth CSV."""
    import tempfile

    import numpy as np

    from lfcs.io.logs.jsonl_log import write_jsonl_log
    from lfcs.simulation.simple import drifting_odometry, simulate_log, waypoint_trajectory
    from lfcs.scans.scan import ScanEvent

    rng = np.random.default_rng(20261213)
    truth = waypoint_trajectory(WALK, step=0.05, turn_step=0.1)
    odom = drifting_odometry(truth, rng=rng)
    events, scan_truth = simulate_log(_office_linemap(dxf), truth, odom, dt=0.1, scan_every=2,
                                      rng=rng, height=WALK_HEIGHT, range_max=20.0)
    events = [ScanEvent(e.t, e.scan.with_ranges(np.round(e.scan.ranges, 3)), e.odom_pose)
              if isinstance(e, ScanEvent) else e for e in events]
    times = [e.t for e in events if isinstance(e, ScanEvent)]
    rows = "".join(f"{t!r},{float(x)!r},{float(y)!r},{float(th)!r}\n"
                   for t, (x, y, th) in zip(times, scan_truth))
    with tempfile.TemporaryDirectory() as tmp:
        log_path = Path(tmp) / "walk.jsonl.gz"
        write_jsonl_log(log_path, events)
        log = log_path.read_bytes()
    return log, ("t,x,y,theta\n" + rows).encode("ascii")


def outputs() -> dict[str, bytes]:
    """File name -> content of every generated sample."""
    dxf = office_dxf()
    log, truth = office_walk(dxf)
    l_dxf = l_office_dxf()
    return {"office.dxf": dxf, "office-layers.toml": OFFICE_LAYERS.encode("utf-8"),
            "office-segments.json": office_segments().encode("utf-8"),
            "office-walk.jsonl.gz": log, "office-walk-truth.csv": truth,
            "l-office.dxf": l_dxf, "l-office-layers.toml": l_office_layers(l_dxf)}


def main(directory: Path = HERE) -> int:
    for name, data in outputs().items():
        (directory / name).write_bytes(data)
        print(f"wrote {directory / name} ({len(data)} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE))
