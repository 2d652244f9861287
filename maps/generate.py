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
    # ezdxf collects the required CLASS entries from a set: fix their order
    doc.classes.add_required_classes(doc.dxfversion)
    doc.classes.classes = dict(sorted(doc.classes.classes.items()))
    stream = io.StringIO()
    doc.write(stream)
    return stream.getvalue().encode("utf-8")


def office_dxf() -> bytes:
    """The office plan as DXF (R2010) bytes, identical on every run."""
    import ezdxf

    fixed = ezdxf.options.write_fixed_meta_data_for_testing
    ezdxf.options.write_fixed_meta_data_for_testing = True  # no timestamps, no random GUIDs
    try:
        return _build_office(ezdxf)
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = fixed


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
    return {"office.dxf": dxf, "office-layers.toml": OFFICE_LAYERS.encode("utf-8"),
            "office-segments.json": office_segments().encode("utf-8"),
            "office-walk.jsonl.gz": log, "office-walk-truth.csv": truth}


def main(directory: Path = HERE) -> int:
    for name, data in outputs().items():
        (directory / name).write_bytes(data)
        print(f"wrote {directory / name} ({len(data)} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE))
