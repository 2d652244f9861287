"""What each layer of a floor plan holds (``lfcs layers``): entities, blocks, length, extent.

:func:`dxf_layer_inventory` walks a DXF's modelspace as the DXF plan reader
does, without selecting layers; :func:`plan_layer_inventory` summarises any
:class:`~lfcs.mapping.plan.Plan` (segments JSON, IFC, plugin readers) per
layer.  Lengths and extents are metres, after the plan's unit.  Each row also
counts the door symbols found on the layer (:func:`lfcs.mapping.doors.door_symbols`)
and gets the role :func:`lfcs.mapping.roles.classify_layer` suggests.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from lfcs.mapping.doors import door_symbols
from lfcs.mapping.roles import classify_layer

__all__ = ["dxf_layer_inventory", "plan_layer_inventory", "layer_rows"]


def _geometry(seg: np.ndarray, layer: np.ndarray, name: str) -> tuple[float, list]:
    """Total length (metres) and ``[w, h]`` extent (metres) of ``name``'s segments."""
    own = seg[layer == name]
    if not len(own):
        return 0.0, [0.0, 0.0]
    pts = own.reshape(-1, 2)
    size = pts.max(0) - pts.min(0)
    length = float(np.hypot(*(own[:, 1] - own[:, 0]).T).sum())
    return round(length, 3), [round(float(size[0]), 3), round(float(size[1]), 3)]


def layer_rows(names, seg, layer, entities: dict, blocks: dict, doors: dict,
               inserts: dict) -> list[dict]:
    """One row per layer (sorted case-insensitively), with its suggested role.

    ``entities``/``blocks``: ``{layer: {type or block name: count}}``;
    ``doors``: door symbols per layer; ``inserts``: ``(block references,
    door-symbol references)`` per layer.
    """
    rows = []
    for name in sorted(set(names), key=lambda n: (n.casefold(), n)):
        length, extent = _geometry(seg, layer, name)
        role, why = classify_layer(name, *inserts.get(name, (0, 0)))
        rows.append({"name": name, "role": role, "role_from": why,
                     "entities": dict(sorted(entities.get(name, {}).items())),
                     "blocks": dict(sorted(blocks.get(name, {}).items())),
                     "door_symbols": int(doors.get(name, 0)),
                     "length_m": length, "extent_m": extent})
    return rows


def _door_counts(seg, group, group_layer, seg_layer):
    """Door symbols per layer and ``(references, door references)`` per layer.

    A block reference is a door symbol when :func:`door_symbols` takes it
    whole; a swing outside such a reference counts on its arc's layer.
    """
    names = {name: k for k, name in enumerate(dict.fromkeys(np.asarray(seg_layer).tolist()))}
    code = np.array([names[n] for n in np.asarray(seg_layer).tolist()], int)
    symbol, swings = door_symbols(seg, group, np.zeros(len(seg), bool), code=code)
    grouped = group >= 0
    refs_all = np.unique(group[grouped])
    which = np.searchsorted(refs_all, group[grouped])
    not_symbol = np.bincount(which, weights=~symbol[grouped], minlength=len(refs_all))
    whole = dict(zip(refs_all.tolist(), (not_symbol == 0).tolist()))
    doors, refs = Counter(), {}
    for g, is_door in whole.items():
        lay = group_layer[g]
        n, d = refs.get(lay, (0, 0))
        refs[lay] = (n + 1, d + int(is_door))
        doors[lay] += int(is_door)
    for arc in swings.chords[:, 0]:
        if group[arc] < 0 or not whole.get(int(group[arc]), False):
            doors[seg_layer[arc]] += 1
    return doors, refs


def dxf_layer_inventory(path, units: str | None = None, sagitta: float = 0.01) -> dict:
    """Per-layer inventory of a DXF's modelspace.

    Returns
    -------
    dict
        ``{"units", "units_source", "scale", "layers": [row, ...]}``; each row
        ``{"name", "role", "role_from", "entities": {TYPE: n}, "blocks":
        {BLOCK: n}, "door_symbols", "length_m", "extent_m": [w, h]}``.
        Entities are the modelspace's, on the layer they are drawn on (an
        INSERT counts once, on its layer); length and extent are of the
        segments on the layer, block contents included (those on block layer
        ``0`` take their INSERT's layer).

    Raises
    ------
    InputError
        What :func:`~lfcs.io.plans.dxf_reader.read_dxf_plan` refuses.
    """
    from lfcs.io.files.textfile import valid_text
    from lfcs.io.plans.dxf_document import read_document, resolve_units, walk_modelspace
    from lfcs.limits import check_extent

    path = Path(path)
    if units is not None:
        resolve_units(None, units, path)
    doc, _ = read_document(path)
    unit, source, scale = resolve_units(doc.header.get("$INSUNITS", 0), units, path)
    msp = doc.modelspace()
    prims = walk_modelspace(doc, path, sagitta / scale)
    seg = np.stack([prims.start[:, :2], prims.end[:, :2]], axis=1) * scale
    check_extent(path, seg)
    ent_layer = [valid_text(n) for n in prims.ent_layer]
    seg_layer = prims.layer
    entities: dict = {}
    for lay, kind in zip(ent_layer, prims.ent_type):
        entities.setdefault(lay, Counter())[kind] += 1
    blocks: dict = {}
    for e in msp.query("INSERT"):
        blocks.setdefault(valid_text(e.dxf.layer), Counter())[valid_text(e.dxf.name)] += 1
    is_insert = np.array([t == "INSERT" for t in prims.ent_type], bool)
    group = np.where(is_insert[prims.ent], prims.ent, -1) if len(seg) else np.zeros(0, int)
    doors, refs = _door_counts(seg, group, ent_layer, seg_layer)
    rows = layer_rows(set(ent_layer) | set(seg_layer.tolist()), seg, seg_layer, entities,
                      blocks, doors, refs)
    return {"units": unit, "units_source": source, "scale": float(scale), "layers": rows}


def plan_layer_inventory(plan) -> dict:
    """Per-layer inventory of a :class:`~lfcs.mapping.plan.Plan` (any reader).

    Entities are the plan's segments (``{"SEGMENT": n}``), or, for a building
    model whose reader counts its elements by class (``plan.counts["read"]``
    keyed by layer), ``{class: elements}``.
    """
    seg = np.asarray(plan.segments, float).reshape(-1, 2, 2)
    layer = np.asarray(plan.layer, dtype=object)
    read = plan.counts.get("read") or {}
    names = set(layer.tolist())
    entities = {n: ({n: int(read[n])} if n in read else
                    {"SEGMENT": int(np.count_nonzero(layer == n))}) for n in names}
    doors, _ = _door_counts(seg, np.full(len(seg), -1), [], layer)
    rows = layer_rows(names, seg, layer, entities, {}, doors, {})
    return {"units": plan.units, "units_source": plan.units_source, "scale": float(plan.scale),
            "layers": rows}
