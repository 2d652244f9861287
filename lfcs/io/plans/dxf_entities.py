"""Walking DXF entities into flat arrays of 3-D segments (drawing units).

The walk turns each supported entity of a layout (modelspace or a block
definition) into straight segments: curves are flattened to chords within a
tolerance, block references are expanded with their full transform.  Each
block definition is walked once per tolerance and its segments cached as
arrays, so an INSERT costs one matrix product however big the block is.

Everything here is in drawing units and in the layout's own coordinates;
:mod:`lfcs.io.plans.dxf_reader` applies units, layers and heights.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from lfcs.io.plans.dxf_curves import (arc_points, batched_arc_points, bulge_arcs, chord_count,
                                max_scale, ocs_matrix, quantize, to_wcs)
from lfcs.io.plans.dxf_primitives import BadEntity, Primitives
from lfcs.limits import limit, limit_message

__all__ = ["Primitives", "BadEntity", "EntityWalker", "SUPPORTED"]

#: Entity types turned into segments (INSERT is expanded).
SUPPORTED = ("LINE", "LWPOLYLINE", "POLYLINE", "ARC", "CIRCLE", "ELLIPSE", "SPLINE", "INSERT")


_Z_UP = (0.0, 0.0, 1.0)
_NO_THICKNESS = (0.0, 0.0, 0.0)

_log = logging.getLogger(__name__)

#: VERTEX flag of a spline frame control point (not on the drawn curve).
_SPLINE_FRAME_VERTEX = 16


def _finite_scalars(handle: str, dxftype: str, *values: float) -> None:
    """:func:`_finite` for plain numbers (no array conversion)."""
    for v in values:
        if not math.isfinite(v):
            raise BadEntity(handle, dxftype, "non-finite coordinate (NaN or infinity)")


def _finite(handle: str, dxftype: str, *values) -> None:
    if not all(math.isfinite(v) for value in values for v in np.ravel(value)):
        raise BadEntity(handle, dxftype, "non-finite coordinate (NaN or infinity)")


class _Builder:
    """Accumulates the segments of one layout walk."""

    def __init__(self):
        self.lines: list = []          # (sx, sy, sz, ex, ey, ez, tx, ty, tz)
        self.line_layer: list = []
        self.line_ent: list = []
        self.chunks: list = []         # tuples of arrays, or [first, stop) runs of arcs
        self.arcs: list = []           # (cx, cy, cz, radius, start, sweep) in the OCS-free case
        self.arc_chords: list = []
        self.arc_thick: list = []
        self.arc_layer: list = []
        self.arc_ent: list = []
        self.out = Primitives(*(np.zeros((0, 3)),) * 3, np.zeros(0, object),
                              np.zeros(0, int), np.zeros(0, int))

    @property
    def current(self) -> int:
        return len(self.out.ent_type) - 1

    def entity(self, dxftype: str, layer: str, handle: str) -> None:
        self.out.ent_type.append(dxftype)
        self.out.ent_layer.append(layer)
        self.out.ent_handle.append(handle)

    def skip(self, dxftype: str, layer: str, nested: bool = False) -> None:
        self.out.skipped.append((dxftype, layer, self.current, nested))

    def arc(self, params: tuple, chords: int, thick: tuple, layer: str) -> None:
        """An arc ``(cx, cy, cz, radius, start, sweep)`` flattened in :meth:`finish`."""
        self.arcs.append(params)
        self.arc_chords.append(chords)
        self.arc_thick.append(thick)
        self.arc_layer.append(layer)
        self.arc_ent.append(self.current)
        if self.chunks and isinstance(self.chunks[-1], list):
            self.chunks[-1][1] += 1
        else:
            self.chunks.append([len(self.arcs) - 1, len(self.arcs)])

    def _arc_columns(self):
        """Segment columns of all batched arcs and each arc's first segment."""
        chords = np.array(self.arc_chords, int)
        pts = batched_arc_points(np.array(self.arcs, float), chords)
        last = np.cumsum(chords + 1) - 1
        not_last = np.ones(len(pts), bool)
        not_last[last] = False
        not_first = np.roll(not_last, 1)
        cols = (pts[not_last], pts[not_first],
                np.repeat(np.array(self.arc_thick, float).reshape(-1, 3), chords, axis=0),
                np.repeat(np.array(self.arc_layer, object), chords),
                np.repeat(np.array(self.arc_ent, int), chords), np.full(int(chords.sum()), -1))
        return cols, np.concatenate([[0], np.cumsum(chords)])

    def polyline(self, vertices: np.ndarray, thick, layer: str) -> None:
        n = len(vertices) - 1
        if n < 1:
            return
        self.chunks.append((vertices[:-1], vertices[1:], np.tile(thick, (n, 1)),
                            np.full(n, layer, object), np.full(n, self.current),
                            np.full(n, -1)))

    def block(self, child: Primitives, matrix: np.ndarray, insert_layer: str) -> None:
        rot, shift = matrix[:3, :3], matrix[3, :3]
        layer = child.layer.copy()
        layer[layer == "0"] = insert_layer
        base = len(self.out.sub_type)
        sub = np.where(child.sub < 0, base + child.ent, base + len(child.ent_type) + child.sub)
        self.out.sub_type.extend(child.ent_type)
        self.out.sub_type.extend(child.sub_type)
        for dxftype, lay, _, _ in child.skipped:
            self.skip(dxftype, insert_layer if lay == "0" else lay, nested=True)
        if len(child):
            self.chunks.append((child.start @ rot + shift, child.end @ rot + shift,
                                child.thick @ rot, layer, np.full(len(child), self.current), sub))

    def finish(self) -> Primitives:
        out = self.out
        parts = list(self.chunks)
        if self.arcs:
            cols, offsets = self._arc_columns()
            parts = [tuple(col[offsets[c[0]]:offsets[c[1]]] for col in cols)
                     if isinstance(c, list) else c for c in parts]
        if self.lines:
            arr = np.array(self.lines, float)
            parts.insert(0, (arr[:, 0:3], arr[:, 3:6], arr[:, 6:9],
                             np.array(self.line_layer, object), np.array(self.line_ent, int),
                             np.full(len(arr), -1)))
        if parts:
            out.start, out.end, out.thick, out.layer, out.ent, out.sub = (
                np.concatenate(col) for col in zip(*parts))
        bad = ~(np.isfinite(out.start).all(1) & np.isfinite(out.end).all(1)
                & np.isfinite(out.thick).all(1))
        if bad.any():
            k = int(out.ent[np.argmax(bad)])
            raise BadEntity(out.ent_handle[k], out.ent_type[k],
                            "non-finite coordinate (NaN or infinity)")
        return out


def _thickness(entity) -> tuple:
    # attributes set in the file live in the namespace's __dict__ (cheaper than dxf.get)
    thickness = vars(entity.dxf).get("thickness", 0.0) or 0.0
    if not thickness:
        return (0.0, 0.0, 0.0)
    ex = np.array(tuple(entity.dxf.get("extrusion", _Z_UP)), float)
    return tuple(ex / np.linalg.norm(ex) * thickness)


class EntityWalker:
    """Turns the entities of a DXF document into :class:`Primitives`.

    Parameters
    ----------
    doc : ezdxf.document.Drawing
        The (read-only) document; block definitions are looked up in it.
    """

    def __init__(self, doc):
        self.doc = doc
        self._cache: dict = {}
        self._any_tol: dict = {}       # blocks of lines only: the same segments at any tolerance
        self._scales: dict = {}        # INSERT scale per linear part (bytes) of the transform
        self._active: set = set()
        self.expanded = 0              # segments copied by INSERTs so far (limit dxf_segments)
        # LINE is handled inline in _walk (the bulk of a plan)
        self._handlers = {"ARC": self._arc, "CIRCLE": self._circle,
                          "LWPOLYLINE": self._lwpolyline, "POLYLINE": self._polyline,
                          "ELLIPSE": self._curve, "SPLINE": self._curve, "INSERT": self._insert}

    def walk(self, entities, tol: float, progress=None) -> Primitives:
        """Segments of ``entities`` with curves flattened within ``tol`` (drawing units).

        Raises
        ------
        BadEntity
            An entity has non-finite or broken geometry, or a block contains itself.
        """
        return self._walk(entities, tol, progress)[0]

    def _walk(self, entities, tol: float, progress=None) -> tuple[Primitives, bool]:
        """:meth:`walk` and whether ``tol`` was used (an entity other than LINE was flattened)."""
        build = _Builder()
        tol_used = False
        entities = list(entities)
        total = len(entities)
        handlers = self._handlers
        out = build.out
        add_type, add_layer, add_handle = (out.ent_type.append, out.ent_layer.append,
                                           out.ent_handle.append)
        add_line, add_line_layer, add_line_ent = (build.lines.append, build.line_layer.append,
                                                  build.line_ent.append)
        for k, entity in enumerate(entities):
            dxftype = entity.dxftype()
            ns = entity.dxf
            try:
                layer, handle = ns.layer, ns.handle or ""
            except Exception as exc:  # noqa: BLE001 -- an unknown or mangled entity type
                raise BadEntity(vars(ns).get("handle") or "?", dxftype,
                                f"unreadable entity ({type(exc).__name__}: {exc})") from None
            add_type(dxftype)
            add_layer(layer)
            add_handle(handle)
            try:
                if dxftype == "LINE":  # the bulk of a plan: inlined, no arrays
                    thick = _thickness(entity) if "thickness" in vars(ns) else _NO_THICKNESS
                    add_line(ns.start.xyz + ns.end.xyz + thick)
                    add_line_layer(layer)
                    add_line_ent(k)
                elif dxftype in handlers:
                    tol_used = True
                    handlers[dxftype](entity, tol, build, layer)
                else:
                    build.skip(dxftype, layer)
            except BadEntity:
                raise
            except Exception as exc:  # noqa: BLE001 -- ezdxf internals on a malformed entity
                raise BadEntity(handle or "?", dxftype,
                                f"invalid geometry ({type(exc).__name__}: {exc})") from None
            if progress is not None and (k % 256 == 255 or k == total - 1):
                progress(k + 1, total)
        return build.finish(), tol_used

    def _arc_like(self, e, build, layer, tol, start_deg, sweep_deg):
        ns = e.dxf
        center, radius = ns.center.xyz, ns.radius
        _finite_scalars(ns.handle, e.dxftype(), *center, radius, start_deg, sweep_deg)
        if radius <= 0:  # counted in the summary's "skipped" line, not dropped silently
            build.skip(f"{e.dxftype()} (radius <= 0)", layer)
            return
        start, sweep = math.radians(start_deg), math.radians(sweep_deg)
        if ocs_matrix(ns.extrusion) is None:  # batched in finish()
            build.arc((*center, radius, start, sweep), chord_count(radius, sweep, tol),
                      _thickness(e), layer)
            return
        pts = arc_points(center, radius, start, sweep, tol)
        build.polyline(to_wcs(pts, ns.extrusion), _thickness(e), layer)

    def _arc(self, e, tol, build, layer):
        a0, a1 = e.dxf.start_angle, e.dxf.end_angle
        _finite_scalars(e.dxf.handle, "ARC", a0, a1)
        sweep = (a1 - a0) % 360.0
        self._arc_like(e, build, layer, tol, a0, sweep if sweep > 0 else 360.0)

    def _circle(self, e, tol, build, layer):
        self._arc_like(e, build, layer, tol, 0.0, 360.0)

    def _lwpolyline(self, e, tol, build, layer):
        values = np.asarray(e.lwpoints.values, float).reshape(-1, 5)
        elevation = float(e.dxf.elevation)
        _finite(e.dxf.handle, "LWPOLYLINE", values[:, [0, 1, 4]], elevation)
        pts = np.column_stack([values[:, :2], np.full(len(values), elevation)])
        self._vertices(e, pts, values[:, 4], e.closed, tol, build, layer)

    def _vertices(self, e, pts, bulges, closed, tol, build, layer):
        if closed and len(pts) > 1:
            pts = np.vstack([pts, pts[:1]])
            bulges = np.append(bulges, 0.0)
        verts = bulge_arcs(pts, bulges, tol) if np.any(bulges) else pts
        build.polyline(to_wcs(verts, e.dxf.extrusion), _thickness(e), layer)

    def _polyline(self, e, tol, build, layer):
        if e.is_poly_face_mesh or e.is_polygon_mesh:
            build.skip("POLYFACE" if e.is_poly_face_mesh else "POLYMESH", layer)
            return
        verts = [v for v in e.vertices if not v.dxf.flags & _SPLINE_FRAME_VERTEX]
        pts = np.array([tuple(v.dxf.location) for v in verts], float).reshape(-1, 3)
        bulges = np.array([v.dxf.bulge for v in verts], float)
        _finite(e.dxf.handle, "POLYLINE", pts, bulges)
        if e.is_3d_polyline:
            closed = np.vstack([pts, pts[:1]]) if e.is_closed else pts
            build.polyline(closed, (0.0, 0.0, 0.0), layer)
            return
        pts[:, 2] = e.dxf.elevation.z
        self._vertices(e, pts, bulges, e.is_closed, tol, build, layer)

    def _curve(self, e, tol, build, layer):
        dxftype = e.dxftype()
        if dxftype == "SPLINE":
            _finite(e.dxf.handle, dxftype, [tuple(p) for p in e.control_points],
                    [tuple(p) for p in e.fit_points], list(e.knots), list(e.weights))
        else:
            _finite(e.dxf.handle, dxftype, tuple(e.dxf.center), tuple(e.dxf.major_axis),
                    e.dxf.ratio, e.dxf.start_param, e.dxf.end_param)
        try:
            pts = [tuple(v) for v in e.flattening(tol, segments=16)]
        except (ValueError, ArithmeticError, IndexError) as exc:  # degenerate curve data
            build.skip(f"{dxftype} (invalid)", layer)
            _log.debug("skipping %s %s: %s", dxftype, e.dxf.handle, exc)
            return
        build.polyline(np.array(pts, float).reshape(-1, 3), (0.0, 0.0, 0.0), layer)

    def _insert(self, e, tol, build, layer):
        if e.block() is None:
            build.skip("INSERT", layer)
            return
        name = e.dxf.name
        if e.mcount > limit("minsert"):
            raise BadEntity(e.dxf.handle, "INSERT", limit_message(
                "minsert", int(e.mcount), f"{e.dxf.row_count} x {e.dxf.column_count}"))
        parts = list(e.multi_insert()) if e.mcount > 1 else [e]
        for part in parts:
            matrix = np.array(list(part.matrix44().rows()), float)
            if not np.isfinite(matrix).all():
                raise BadEntity(e.dxf.handle, "INSERT", "non-finite coordinate (NaN or infinity)")
            linear = matrix[:3, :3].tobytes()
            scale = self._scales.get(linear)
            if scale is None:
                scale = self._scales[linear] = max_scale(matrix)
            if scale == 0.0:
                continue
            child = self.block_primitives(name, tol / scale, e.dxf.handle)
            self.expanded += len(child)
            if self.expanded > limit("dxf_segments"):
                raise BadEntity(e.dxf.handle, "INSERT", limit_message(
                    "dxf_segments", self.expanded, f"inserting block {name!r}"))
            build.block(child, matrix, layer)

    def block_primitives(self, name: str, tol: float, handle: str = "?") -> Primitives:
        """The cached segments of block ``name`` (block coordinates)."""
        if name in self._any_tol:
            return self._any_tol[name]
        key = (name, quantize(tol))
        if key in self._cache:
            return self._cache[key]
        if name in self._active:
            raise BadEntity(handle, "INSERT", f"block {name!r} contains itself")
        if len(self._active) >= limit("block_depth"):
            raise BadEntity(handle, "INSERT", limit_message(
                "block_depth", len(self._active) + 1, f"at block {name!r}"))
        self._active.add(name)
        try:
            prims, tol_used = self._walk(self.doc.blocks.get(name), key[1])
        finally:
            self._active.discard(name)
        self._cache[key] = prims
        if not tol_used:
            self._any_tol[name] = prims
        return prims
