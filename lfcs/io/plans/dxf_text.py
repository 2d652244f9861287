"""Text labels of a DXF plan: where TEXT and MTEXT entities say something (room names).

A plan names its rooms with text placed inside them, usually on an
annotation layer that the map itself leaves out; :func:`text_labels` keeps
the text of every layer of the modelspace with the centre of its box (the
insertion point moved by the alignment, the width estimated as 0.6 times
the character height per character), in metres, so that
:func:`lfcs.mapping.rooms.derive_rooms` can name the rooms it finds.
Text inside blocks (room stamps with attributes) is not read.
"""

from __future__ import annotations

import math

__all__ = ["text_labels", "MAX_LABELS"]

#: Most labels kept (a plan annotated with thousands of dimensions keeps the first).
MAX_LABELS = 10_000
_WIDTH = 0.6  # character width per character height (an estimate: fonts differ)


def _box_centre(x, y, width, height, rotation_deg, fx, fy):
    """Centre of a ``width`` x ``height`` box whose point at fractions (fx, fy) is (x, y)."""
    dx, dy = (0.5 - fx) * width, (0.5 - fy) * height
    c, s = math.cos(math.radians(rotation_deg)), math.sin(math.radians(rotation_deg))
    return x + c * dx - s * dy, y + s * dx + c * dy


def _text(e):
    """(text, centre x, centre y, character height) of a TEXT entity (drawing units)."""
    ns = e.dxf
    text, h = ns.text, float(ns.get("height", 1.0) or 1.0)
    halign, valign = int(ns.get("halign", 0) or 0), int(ns.get("valign", 0) or 0)
    x, y = tuple(ns.insert)[:2]
    if (halign or valign) and ns.hasattr("align_point"):
        x, y = tuple(ns.align_point)[:2]
    fx = {0: 0.0, 1: 0.5, 2: 1.0, 3: 0.0, 4: 0.5, 5: 0.0}.get(halign, 0.0)
    fy = {0: 0.0, 1: 0.0, 2: 0.5, 3: 1.0}.get(valign, 0.0)
    if halign == 4:  # "middle": the centre of the text
        fy = 0.5
    cx, cy = _box_centre(x, y, _WIDTH * h * len(text), h, float(ns.get("rotation", 0.0) or 0.0),
                         fx, fy)
    return text, cx, cy, h


def _mtext(e):
    """(text, centre x, centre y, character height) of an MTEXT entity (drawing units)."""
    ns = e.dxf
    text = e.plain_text()
    h = float(ns.get("char_height", 1.0) or 1.0)
    lines = text.split("\n") or [""]
    width, height = _WIDTH * h * max(len(line) for line in lines), h * len(lines)
    point = int(ns.get("attachment_point", 1) or 1)
    fx, fy = ((point - 1) % 3) / 2.0, 1.0 - ((point - 1) // 3) / 2.0
    x, y = tuple(ns.insert)[:2]
    rotation = float(ns.get("rotation", 0.0) or 0.0)
    return text, *_box_centre(x, y, width, height, rotation, fx, fy), h


def text_labels(doc, scale: float, valid_text=str) -> list[dict]:
    """The text labels of the modelspace, metres.

    Parameters
    ----------
    doc : ezdxf.document.Drawing
    scale : float
        Metres per drawing unit.
    valid_text : callable
        Cleans a string read from the file (undecodable bytes).

    Returns
    -------
    list of dict
        ``{"text": str, "at": [x, y], "height": h, "layer": str}`` (metres;
        an MTEXT's lines joined by ``"\n"``), non-empty texts at finite
        positions, at most :data:`MAX_LABELS`.
    """
    out = []
    for e in doc.modelspace().query("TEXT MTEXT"):
        try:
            text, x, y, h = (_text if e.dxftype() == "TEXT" else _mtext)(e)
        except Exception:  # noqa: BLE001 -- a mangled label is no geometry: leave it out
            continue
        lines = (" ".join(line.split()) for line in valid_text(text).split("\n"))
        text = "\n".join(line for line in lines if line)
        if not text or not all(math.isfinite(v) for v in (x, y, h)):
            continue
        out.append({"text": text, "at": [x * scale, y * scale], "height": h * scale,
                    "layer": valid_text(e.dxf.layer)})
        if len(out) >= MAX_LABELS:
            break
    return out
