"""IFC plan reader: a storey cut at scanning heights into oriented faces with height intervals.

For a storey, every element that a 2D laser can see is meshed in world
coordinates by the ifcopenshell geometry kernel (openings subtracted).  The
heights where any element's section can change (vertex heights: sills,
heads, tops) split the storey into *bands*; each band is cut once
(:func:`lfcs.mapping.mesh_section.section_triangles`), faces touching an
opposite face are removed (:func:`~lfcs.mapping.mesh_section.cancel_coincident`),
and a face found unchanged in consecutive bands gets the union of their
intervals.  Every face therefore carries its true height interval above the
storey floor, and a door opening is a gap at the heights where it is open.

Element policy (see ``docs/ifc.md``): walls, columns, curtain-wall members,
railings, furniture, building-element proxies and plates are cut (opaque);
windows and curtain-wall plates are cut as **transparent**; doors are cut
only where they are glass (a glazed door: transparent faces at the heights of
its glass, see :mod:`lfcs.io.plans.ifc.meshing`), elsewhere a doorway is free
space; slabs, coverings (ceilings), beams, roofs,
stairs, members outside curtain walls, spaces and annotations are not cut.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfcs.errors import InputError
from lfcs.io.plans.ifc.meshing import mesh_elements, mesh_with_glass
from lfcs.io.plans.ifc.model import find_storey, open_model, require_ifcopenshell, summary
from lfcs.mapping.map_covariance import DEFAULT_SIGMA
from lfcs.mapping.mesh_section import (band_levels, cancel_coincident, outline_rectangle,
                                       section_triangles)
from lfcs.mapping.plan import Plan, PlanReadOptions
from lfcs.mapping.rooms import footprint

__all__ = ["IfcPlanReader", "read_ifc_plan", "read_storey", "StoreyCut", "mesh_elements",
           "element_layer", "OPAQUE", "TRANSPARENT", "GLAZED_ONLY", "DEFAULT_HEIGHTS"]

#: Scanning heights above the floor cut when none are asked, metres.
DEFAULT_HEIGHTS = (0.3, 1.0, 2.0)
#: Half-height of the band of its own each asked height gets, metres.
THIN = 0.005
#: Classes cut as opaque faces (subtypes included).
OPAQUE = ("IfcWall", "IfcColumn", "IfcRailing", "IfcFurnishingElement",
          "IfcBuildingElementProxy", "IfcCurtainWall")
#: Classes cut as transparent faces.
TRANSPARENT = ("IfcWindow", "IfcPlate")
#: Classes cut only where they are glass, as transparent faces (a glazed door).
GLAZED_ONLY = ("IfcDoor",)


def element_layer(e) -> tuple[str | None, bool]:
    """``(layer, transparent)`` of an element, ``(None, False)`` when it is not cut."""
    if e.is_a("IfcMember"):  # mullions of a curtain wall only
        parent = [r.RelatingObject for r in getattr(e, "Decomposes", ()) or ()]
        return ("IfcCurtainWall", False) if any(p.is_a("IfcCurtainWall") for p in parent) \
            else (None, False)
    for name in TRANSPARENT + GLAZED_ONLY:
        if e.is_a(name):
            return name, True
    for name in OPAQUE:
        if e.is_a(name):
            return name, False
    return None, False


def _pack(meshes):
    """All triangles of each transparency in one array, with their element and layer."""
    packs = {}
    for transparent in (False, True):
        parts = [(k, layer, tri) for k, (layer, t, tri) in enumerate(meshes) if t == transparent]
        if parts:
            tri = np.concatenate([p[2] for p in parts])
            elem = np.concatenate([np.full(len(p[2]), k) for k, p in enumerate(parts)])
            packs[transparent] = (tri, elem, np.array([p[1] for p in parts], dtype=object))
    return packs


def _cut_band(packs, h, tol):
    """Faces of all meshes at height ``h``, coincident ones merged, per transparency."""
    segs, labels, glass = [], [], []
    for transparent, (tri, elem, layers) in packs.items():
        seg, idx = section_triangles(tri, h)
        lab = layers[elem[idx]]
        if transparent:  # one pane-sized rectangle per window, not its frame pieces
            owner = elem[idx]
            rects = [(outline_rectangle(seg[owner == k]), layers[k]) for k in np.unique(owner)]
            rects = [(r, lay) for r, lay in rects if len(r)]
            seg = np.concatenate([r for r, _ in rects]) if rects else np.zeros((0, 2, 2))
            lab = np.concatenate([np.full(len(r), lay, dtype=object) for r, lay in rects]) \
                if rects else np.zeros(0, object)
        seg, lab = cancel_coincident(seg, lab, tol)
        segs.append(seg)
        labels.append(lab)
        glass.append(np.full(len(seg), transparent))
    if not segs:
        return np.zeros((0, 2, 2)), np.zeros(0, object), np.zeros(0, bool)
    return np.concatenate(segs), np.concatenate(labels), np.concatenate(glass)


def _bands(meshes, floor, top, heights, tol):
    """``(lo, hi)`` height bands above ``floor`` between the meshes' horizontal facets.

    A prism's section changes only at its horizontal facets (floor, sills,
    heads, tops); sloped facets (a roof-clipped wall, a stair railing) change
    it continuously, so each asked height also gets a band of its own,
    ``h -+ THIN``, cut at ``h`` exactly (its faces are joined to the
    neighbouring bands' when equal, so prisms keep their whole interval).
    """
    levels = [np.asarray([h + d for h in heights for d in (-THIN, THIN)]) + floor]
    # (a facet level within THIN of an asked height is dropped below)
    for _, _, tri in meshes:
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        flat = np.abs(n[:, 2]) >= 0.999 * np.linalg.norm(n, axis=1)
        levels.append(tri[flat][:, :, 2].ravel())
    levels = band_levels(np.concatenate(levels) - floor, 0.0, top - floor, tol)
    h = np.asarray(heights, float)
    inside = np.abs(levels[:, None] - h[None, :]) < THIN - tol / 2
    levels = levels[~inside.any(axis=1)]  # the thin band is cut at h exactly, once
    return list(zip(levels[:-1], levels[1:]))


def _cut_height(lo, hi, heights) -> float:
    """Where a band is cut: at the asked height it holds (its own thin band), else mid-band."""
    inside = [h for h in heights if lo < h < hi]
    return float(inside[0]) if inside else 0.5 * (lo + hi)


def _at_heights(faces, heights, tol):
    """The faces whose interval holds one of ``heights`` (all when ``None``)."""
    if heights is None:
        return faces
    if not faces:
        return faces
    h = np.asarray(heights, float)
    z = np.array([(f[1][0], f[1][1]) for f in faces], float)
    keep = ((z[:, :1] - tol <= h[None]) & (h[None] <= z[:, 1:] + tol)).any(axis=1)
    return [f for f, k in zip(faces, keep) if k]


def _stack(band_results, tol):
    """Join faces equal (to ``tol``) in consecutive bands: one face, one interval.

    Returns ``[((key, layer, transparent), (lo, hi, segment)), ...]``.
    """
    parts = [(k, lo, hi, r) for k, (lo, hi, r) in enumerate(band_results) if len(r[0])]
    if not parts:
        return []
    seg = np.concatenate([r[0] for *_, r in parts])
    lab = np.concatenate([r[1] for *_, r in parts])
    glass = np.concatenate([r[2] for *_, r in parts]).astype(bool)
    band = np.concatenate([np.full(len(r[0]), k) for k, *_, r in parts])
    lo = np.concatenate([np.full(len(r[0]), b0) for _, b0, _, r in parts])
    hi = np.concatenate([np.full(len(r[0]), b1) for _, _, b1, r in parts])
    keys = np.round(seg.reshape(-1, 4) / tol).astype(np.int64)
    lab_code = np.unique(lab.astype(str), return_inverse=True)[1].ravel()
    gid = np.unique(np.column_stack([keys, lab_code, glass]), axis=0, return_inverse=True)[1]
    gid = gid.ravel()
    order = np.lexsort((band, gid))
    g, b = gid[order], band[order]
    order = order[np.r_[True, (g[1:] != g[:-1]) | (b[1:] != b[:-1])]]  # one per band
    g, b = gid[order], band[order]
    start = np.r_[True, (g[1:] != g[:-1]) | (b[1:] != b[:-1] + 1)]  # bands are contiguous
    first = order[start]
    last = order[np.r_[np.flatnonzero(start)[1:] - 1, len(order) - 1]]
    return [((tuple(keys[i]), lab[i], bool(glass[i])), (float(lo[i]), float(hi[j]), seg[i]))
            for i, j in zip(first, last)]


@dataclass
class StoreyCut:
    """A storey's plan with what it was cut from.

    Attributes
    ----------
    plan : Plan
        Faces with heights above the storey floor, metres.
    storey : Storey
    meshes : list of (str, bool, ndarray (T, 3, 3))
        ``(layer, transparent, triangles)`` per element cut, world coordinates,
        metres (a glazed door: its glass triangles only).
    """

    plan: Plan
    storey: object
    meshes: list


def read_ifc_plan(path, options: PlanReadOptions | None = None) -> Plan:
    """Read one storey of an IFC model as a :class:`Plan` (metres, heights above its floor)."""
    return read_storey(path, options).plan


def read_storey(path, options: PlanReadOptions | None = None) -> StoreyCut:
    """Read one storey: its :class:`Plan` and the element meshes it was cut from."""
    options = options or PlanReadOptions()
    require_ifcopenshell(path)
    model = open_model(path)
    storey = find_storey(model, options.storey)
    meshes = _storey_meshes(model, storey)
    if not meshes:
        raise InputError(path, f"storey {storey.name!r} has no wall, column, window or other "
                               "element to cut")
    tol = 1e-3
    floor = storey.elevation
    top = storey.top if storey.top is not None else max(float(tri[:, :, 2].max())
                                                        for _, _, tri in meshes)
    heights = options.heights or list(DEFAULT_HEIGHTS)
    packs = _pack(meshes)
    results = [(lo, hi, _cut_band(packs, floor + _cut_height(lo, hi, heights), tol))
               for lo, hi in _bands(meshes, floor, top, heights, tol)]
    faces = _at_heights(_stack(results, tol), heights, tol)
    if not faces:
        raise InputError(path, f"storey {storey.name!r}: no face at the heights asked")
    plan = _plan(path, model, storey, faces, meshes)
    plan.rooms = _rooms(model, storey)
    return StoreyCut(plan, storey, meshes)


def _storey_meshes(model, storey) -> list:
    """``(layer, transparent, triangles)`` of the storey's elements that are cut."""
    chosen = {}
    for e in model.elements(storey):
        layer, transparent = element_layer(e)
        if layer is not None:
            chosen[e.id()] = (layer, transparent)
    elements = [model.file.by_id(i) for i in chosen]
    out = []
    for e, tri, glass in mesh_with_glass(elements, model.file, _glazed_only):
        layer, transparent = chosen[e.id()]
        if _glazed_only(e):  # a door: its glass only, the rest of a doorway is free
            tri = tri[glass]
        if len(tri):
            out.append((layer, transparent, tri))
    return out


def _glazed_only(e) -> bool:
    return any(e.is_a(name) for name in GLAZED_ONLY)


def _rooms(model, storey) -> list:
    """``IfcSpace`` footprints: each space's mesh cut 0.5 m above its lowest point."""
    out = []
    for space, tri in mesh_elements(model.spaces(storey)):
        ring = footprint(section_triangles(tri, float(tri[:, :, 2].min()) + 0.5)[0])
        if ring is not None:
            name = str(space.LongName or space.Name or f"#{space.id()}")
            out.append({"name": name, "polygon": np.round(ring, 4).tolist()})
    return out


def _plan(path, model, storey, faces, meshes) -> Plan:
    n = len(faces)
    seg = np.array([f[1][2] for f in faces], float).reshape(n, 2, 2)
    z = np.array([[f[1][0], f[1][1]] for f in faces], float).reshape(n, 2)
    layer = np.array([f[0][1] for f in faces], dtype=object)
    glass = np.array([f[0][2] for f in faces], bool)
    read = {}
    for lay, _t, _tri in meshes:  # (a door is counted when it has glass)
        read[lay] = read.get(lay, 0) + 1
    counts = {"read": read, "skipped": {}, "storey": storey.name, "summary": summary(model)}
    return Plan(segments=seg, layer=layer, handle=np.full(n, "", dtype=object), z=z,
                transparent=glass, faces=np.full(n, "left", dtype=object),
                sigma=np.full(n, DEFAULT_SIGMA), units="m" if model.unit == 1.0 else
                model.unit_name, units_source="IfcUnitAssignment", scale=model.unit,
                counts=counts, layers=sorted(set(read)), source=str(path))


class IfcPlanReader:
    """IFC building models (ifcopenshell): a storey's sections with true height intervals."""

    def __init__(self, params=None):
        self.params = params

    def read(self, path, options: PlanReadOptions | None = None) -> Plan:
        """See :func:`read_ifc_plan`."""
        return read_ifc_plan(path, options)
