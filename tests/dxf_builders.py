"""Synthetic DXF documents for the reader tests, built with ezdxf.

Each builder returns an ezdxf document; :func:`save` writes it into a test's
``tmp_path``.  Geometry is chosen so the expected segments are known exactly.
"""

from __future__ import annotations

import math

import ezdxf
import numpy as np


def new_doc(insunits: int = 6):
    """An empty R2013 document with ``$INSUNITS`` set."""
    doc = ezdxf.new("R2013")
    doc.header["$INSUNITS"] = insunits
    return doc


def save(doc, tmp_path, name: str = "plan.dxf"):
    """Write ``doc`` to ``tmp_path / name`` and return the path."""
    path = tmp_path / name
    doc.saveas(path)
    return path


def room(doc, width: float = 4.0, depth: float = 3.0, layer: str = "walls", origin=(0.0, 0.0)):
    """Four LINEs of a ``width`` x ``depth`` rectangle; returns their corners in order."""
    x0, y0 = origin
    corners = [(x0, y0), (x0 + width, y0), (x0 + width, y0 + depth), (x0, y0 + depth)]
    msp = doc.modelspace()
    for a, b in zip(corners, corners[1:] + corners[:1]):
        msp.add_line(a, b, dxfattribs={"layer": layer})
    return corners


def double_wall(doc, length: float = 5.0, thickness: float = 0.2, layer: str = "walls"):
    """A wall drawn as two parallel LINEs ``thickness`` apart, closed by end caps."""
    msp = doc.modelspace()
    msp.add_line((0, 0), (length, 0), dxfattribs={"layer": layer})
    msp.add_line((0, thickness), (length, thickness), dxfattribs={"layer": layer})
    msp.add_line((0, 0), (0, thickness), dxfattribs={"layer": layer})
    msp.add_line((length, 0), (length, thickness), dxfattribs={"layer": layer})


def affine(insert=(0.0, 0.0), rotation_deg: float = 0.0, scale=(1.0, 1.0), base=(0.0, 0.0)):
    """3x3 homogeneous 2-D matrix of a block reference (column vectors).

    ``p_world = T(insert) R(rotation) S(scale) T(-base) p_block`` -- the DXF
    definition, written independently of ezdxf for known answers.
    """
    c, s = math.cos(math.radians(rotation_deg)), math.sin(math.radians(rotation_deg))
    t_ins = np.array([[1, 0, insert[0]], [0, 1, insert[1]], [0, 0, 1]], float)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], float)
    sca = np.diag([scale[0], scale[1], 1.0])
    t_base = np.array([[1, 0, -base[0]], [0, 1, -base[1]], [0, 0, 1]], float)
    return t_ins @ rot @ sca @ t_base


def apply(matrix: np.ndarray, points) -> np.ndarray:
    """Apply a 3x3 homogeneous matrix to ``(N, 2)`` points."""
    pts = np.asarray(points, float).reshape(-1, 2)
    return (np.column_stack([pts, np.ones(len(pts))]) @ matrix.T)[:, :2]


def nested_blocks(doc):
    """LEAF (two LINEs, layers "0" and "fixed") inside DOOR (rotated 90, scaled 2,
    base point (1, 1)), DOOR inserted mirrored, rotated 30 and scaled.

    Returns
    -------
    insert : the modelspace INSERT entity
    expected : ndarray, shape (2, 2, 2)
        World segments of the LEAF lines, in LEAF order.
    """
    leaf = doc.blocks.new("LEAF")
    leaf_lines = [((0.0, 0.0), (1.0, 0.0)), ((0.0, 0.0), (0.0, 0.5))]
    leaf.add_line(*leaf_lines[0], dxfattribs={"layer": "0"})
    leaf.add_line(*leaf_lines[1], dxfattribs={"layer": "fixed"})
    door = doc.blocks.new("DOOR", base_point=(1.0, 1.0))
    door.add_blockref("LEAF", (2.0, 1.0), dxfattribs={"rotation": 90.0, "xscale": 2.0,
                                                       "yscale": 2.0, "layer": "0"})
    insert = doc.modelspace().add_blockref(
        "DOOR", (10.0, 5.0), dxfattribs={"xscale": -1.5, "yscale": 1.5, "rotation": 30.0,
                                         "layer": "doors"})
    inner = affine((2.0, 1.0), 90.0, (2.0, 2.0))
    outer = affine((10.0, 5.0), 30.0, (-1.5, 1.5), base=(1.0, 1.0))
    expected = np.array([apply(outer @ inner, line) for line in leaf_lines])
    return insert, expected


def l_building(doc, k: float = 1.0, door_swing: bool = False):
    """An L-shaped building in drawing units of ``k`` per metre: the bar [0,12]x[0,6] and the
    wing [0,6]x[6,12], walls 0.2 m thick (two polylines, a 1 m entrance at x 2-3 in the
    bottom wall closed by jamb lines), a single-line partition at y = 6 with a 0.9 m door at
    x 2.0-2.9, TEXT "Office" in the wing and MTEXT "Hall" / "40 m2" in the bar (layer
    "text"); with ``door_swing`` a 90 degree swing of 0.9 m and its leaf at the door
    (layer "doors").  Indoor area inside the walls 97.44 m2; the notch (outdoors, inside the
    convex hull) 18 m2."""
    msp = doc.modelspace()

    def pl(points, layer="walls"):
        msp.add_lwpolyline([(x * k, y * k) for x, y in points], dxfattribs={"layer": layer})

    pl([(2, 0), (0, 0), (0, 12), (6, 12), (6, 6), (12, 6), (12, 0), (3, 0)])
    pl([(2, 0.2), (0.2, 0.2), (0.2, 11.8), (5.8, 11.8), (5.8, 5.8), (11.8, 5.8), (11.8, 0.2),
        (3, 0.2)])
    pl([(2, 0), (2, 0.2)])
    pl([(3, 0), (3, 0.2)])
    pl([(0.2, 6), (2.0, 6)])
    pl([(2.9, 6), (5.8, 6)])
    msp.add_text("Office", height=0.3 * k, dxfattribs={"insert": (2.5 * k, 9 * k),
                                                        "layer": "text"})
    msp.add_mtext("Hall\\P40 m2", dxfattribs={"insert": (8 * k, 3.5 * k), "char_height": 0.3 * k,
                                              "layer": "text"})
    if door_swing:
        msp.add_arc((2.0 * k, 6 * k), 0.9 * k, 0, 90, dxfattribs={"layer": "doors"})
        msp.add_line((2.0 * k, 6 * k), (2.0 * k, 6.9 * k), dxfattribs={"layer": "doors"})
    return doc
