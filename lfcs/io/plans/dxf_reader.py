"""DXF floor plans to :class:`~lfcs.mapping.plan.Plan` (metres), with ezdxf.

Supported entities: LINE, LWPOLYLINE and POLYLINE (bulges become arcs), ARC,
CIRCLE, ELLIPSE and SPLINE (flattened to chords within ``options.sagitta``
metres), INSERT (block references, nested, scaled, mirrored, rotated, MINSERT
arrays, exploded with their full transform).  Everything else (TEXT, MTEXT,
DIMENSION, HATCH, POINT, ...) is skipped and counted.  Only the modelspace
is read; the file is opened read-only and never written.

Units: ``$INSUNITS`` unless ``options.units`` overrides it; unitless drawings
are read as metres.  Heights: an entity with thickness ``t`` at elevation
``e`` spans ``[e, e + t]``; without thickness, all heights; a layer config
``z`` overrides both.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from lfcs.errors import InputError
from lfcs.io.files.textfile import valid_text
from lfcs.io.plans.dxf_document import read_document, resolve_units, walk_modelspace
from lfcs.io.plans.dxf_entities import Primitives
from lfcs.io.plans.dxf_text import text_labels
from lfcs.mapping.doors import apply_doors
from lfcs.mapping.layers import LayerConfig, matches_any
from lfcs.mapping.plan import Plan, PlanReadOptions

__all__ = ["read_dxf_plan", "DxfPlanReader"]


def _heights(prims: Primitives, scale: float) -> np.ndarray:
    """``(N, 2)`` height intervals in metres from elevation and thickness."""
    if not prims.thick.any():  # no thickness anywhere: all heights
        return np.tile([-np.inf, np.inf], (len(prims), 1))
    zs = np.column_stack([prims.start[:, 2], prims.end[:, 2],
                          prims.start[:, 2] + prims.thick[:, 2],
                          prims.end[:, 2] + prims.thick[:, 2]]) * scale
    z = np.column_stack([zs.min(1), zs.max(1)])
    z[~np.any(prims.thick != 0.0, axis=1)] = (-np.inf, np.inf)
    return z


def _layer_table(prims: Primitives, options: PlanReadOptions):
    """Per distinct layer: selected?, z override, transparent, sigma, role."""
    config = options.layer_config or LayerConfig()
    if isinstance(config, dict):
        config = LayerConfig.model_validate(config)
    names = sorted(set(prims.layer.tolist()) | set(prims.ent_layer)
                   | {s[1] for s in prims.skipped}, key=str.lower)
    table = {}
    for name, s in config.resolve(names).items():
        table[name] = (s.include and matches_any(name, options.layers), s.z,
                       s.transparent, s.sigma, s.role)
    return table


def _layer_codes(layer: np.ndarray) -> tuple[list, np.ndarray]:
    """Distinct layer names (first-seen order) and each segment's index into them."""
    names = layer.tolist()
    index = {name: k for k, name in enumerate(dict.fromkeys(names))}
    return list(index), np.fromiter(map(index.__getitem__, names), np.int64, len(names))


def _per_segment(prims: Primitives, table: dict, scale: float):
    uniq, inverse = _layer_codes(prims.layer)
    rows = [table[name] for name in uniq]
    keep = np.array([r[0] for r in rows], bool)[inverse]
    z = _heights(prims, scale)
    for i, row in enumerate(rows):
        if row[1] is not None:
            z[inverse == i] = row[1]
    transparent = np.array([r[2] for r in rows], bool)[inverse]
    sigma = np.array([r[3] for r in rows], float).reshape(-1)[inverse] if rows else np.zeros(0)
    return keep, z, transparent, sigma


def _door_inputs(prims: Primitives, table: dict):
    """Per segment: its top-level block reference (``-1``: none) and whether it, or that
    reference, is on a layer of role ``doors`` (:func:`lfcs.mapping.doors.door_symbols`)."""
    is_insert = np.array([t == "INSERT" for t in prims.ent_type], bool).reshape(-1)
    ent = prims.ent
    group = np.where(is_insert[ent], ent, -1) if len(ent) else np.zeros(0, int)
    doors = {name for name, row in table.items() if row[4] == "doors"}
    if not doors:
        return group, np.zeros(len(ent), bool)
    on_layer = np.array([name in doors for name in prims.layer.tolist()], bool)
    ref_on = np.array([valid_text(name) in doors for name in prims.ent_layer], bool).reshape(-1)
    return group, on_layer | (ref_on[ent] & is_insert[ent])


def _tally(kinds) -> dict:
    """``{kind: count}`` sorted by kind."""
    return dict(sorted(Counter(kinds).items()))


def _counts(prims: Primitives, keep: np.ndarray, table: dict) -> dict:
    """Reader statistics (see :func:`read_dxf_plan`)."""
    n_ent = len(prims.ent_type)
    ent_type = np.array(prims.ent_type, dtype=object)
    layer_ok = np.array([table[name][0] for name in prims.ent_layer], bool).reshape(-1)
    has_seg = np.bincount(prims.ent, minlength=n_ent).astype(bool)
    has_kept = np.bincount(prims.ent[keep], minlength=n_ent).astype(bool)
    top = [(t, table[lay][0], k) for t, lay, k, nested in prims.skipped if not nested]
    top_skipped = np.zeros(n_ent, bool)
    top_skipped[[k for _, _, k in top]] = True
    read = ~top_skipped & (has_kept | (~has_seg & layer_ok))
    used = np.zeros(len(prims.sub_type), bool)  # sorted distinct block entities, no hashing
    used[prims.sub[keep & (prims.sub >= 0)]] = True
    subs = np.flatnonzero(used)
    excluded = [t for t, ok, _ in top if not ok] + list(ent_type[~top_skipped & ~read])
    return {
        "read": _tally(ent_type[read]),
        "skipped": _tally(t for t, ok, _ in top if ok),
        "excluded": _tally(excluded),
        "blocks": {"read": _tally(np.asarray(prims.sub_type, dtype=object)[subs].tolist()),
                   "skipped": _tally(t for t, lay, _, nested in prims.skipped
                                     if nested and table[lay][0])},
    }


def read_dxf_plan(path, options: PlanReadOptions | None = None) -> Plan:
    """Read the modelspace of a DXF file as a :class:`~lfcs.mapping.plan.Plan` in metres.

    Parameters
    ----------
    path : path-like
    options : PlanReadOptions, optional
        Layer globs, layer config, unit override, sagitta (metres), progress.

    Returns
    -------
    Plan
        Segments ``(N, 2, 2)`` in metres; ``handle`` is the entity handle (the
        top-level INSERT's for block children), ``layer`` the effective layer
        (block entities on layer ``"0"`` take their INSERT's), ``faces`` all
        ``"auto"``.  ``counts`` holds ``read``/``skipped``/``excluded``
        (modelspace entities by type: turned into segments, unsupported, on
        deselected layers) and ``blocks`` (``read``/``skipped`` entities inside
        expanded blocks, per instance).  ``layers`` lists the layers that carry
        geometry.  Door symbols are left out (``options.doors``; see
        :func:`lfcs.mapping.doors.apply_doors`): ``doors`` holds the doors
        found, ``counts["doors"]`` what was done.

    Raises
    ------
    InputError
        Missing, empty, truncated or non-DXF file, non-finite coordinates
        (naming the entity handle), unknown ``options.units``, or no
        entities on the selected layers (listing the available ones).
    """
    path = Path(path)
    options = options or PlanReadOptions()
    if options.units is not None:
        resolve_units(None, options.units, path)
    doc, repairs = read_document(path)
    units, source, scale = resolve_units(doc.header.get("$INSUNITS", 0), options.units, path)
    prims = walk_modelspace(doc, path, options.sagitta / scale, options.progress)
    table = _layer_table(prims, options)
    keep, z, transparent, sigma = _per_segment(prims, table, scale)
    layers = sorted(set(prims.layer.tolist()), key=str.lower)
    if not keep.any():
        listed = ", ".join(layers) or "none"
        raise InputError(path, f"no entities on the selected layers (available: {listed})")
    segments = np.stack([prims.start[:, :2], prims.end[:, :2]], axis=1) * scale
    handles = np.asarray([valid_text(h) for h in prims.ent_handle], dtype=object)[prims.ent]
    plan = Plan(segments=segments, layer=prims.layer.astype(object), handle=handles, z=z,
                transparent=transparent, faces=np.full(len(segments), "auto", dtype=object),
                sigma=sigma, units=units, units_source=source, scale=scale,
                counts={**_counts(prims, keep, table), **repairs}, layers=layers,
                source=str(path), labels=text_labels(doc, scale, valid_text))
    return apply_doors(plan, *_door_inputs(prims, table), options.doors, keep,
                       code=_layer_codes(prims.layer)[1])


class DxfPlanReader:
    """DXF floor plans (ezdxf): lines, polylines, arcs, circles, ellipses, splines, blocks."""

    def __init__(self, params=None):
        self.params = params

    def read(self, path, options: PlanReadOptions | None = None) -> Plan:
        """See :func:`read_dxf_plan`."""
        return read_dxf_plan(path, options)

    def layer_inventory(self, path, units: str | None = None) -> dict:
        """What each layer holds (``lfcs layers``): see
        :func:`lfcs.io.plans.layer_inventory.dxf_layer_inventory`."""
        from lfcs.io.plans.layer_inventory import dxf_layer_inventory

        return dxf_layer_inventory(path, units=units)

