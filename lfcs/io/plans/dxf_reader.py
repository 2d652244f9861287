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

import logging
from collections import Counter
from pathlib import Path

import numpy as np

from lfcs.errors import InputError
from lfcs.io.files.textfile import valid_text
from lfcs.io.plans.dxf_entities import BadEntity, EntityWalker, Primitives
from lfcs.io.plans.dxf_text import text_labels
from lfcs.mapping.doors import apply_doors
from lfcs.mapping.layers import LayerConfig, matches_any
from lfcs.mapping.plan import Plan, PlanReadOptions
from lfcs.mapping.plausibility import UNITS  # units accepted by --units, metres per unit

__all__ = ["read_dxf_plan", "DxfPlanReader", "UNITS", "INSUNITS", "resolve_units", "valid_text",
           "read_document", "walk_modelspace"]


#: ``$INSUNITS`` code -> (unit name, metres per unit).
INSUNITS = {
    1: ("in", 0.0254), 2: ("ft", 0.3048), 3: ("mi", 1609.344), 4: ("mm", 0.001),
    5: ("cm", 0.01), 6: ("m", 1.0), 7: ("km", 1000.0), 8: ("uin", 2.54e-8),
    9: ("mil", 2.54e-5), 10: ("yd", 0.9144), 11: ("angstrom", 1e-10), 12: ("nm", 1e-9),
    13: ("um", 1e-6), 14: ("dm", 0.1), 15: ("dam", 10.0), 16: ("hm", 100.0),
    17: ("Gm", 1e9), 21: ("us-ft", 1200.0 / 3937.0),
}

logging.getLogger("ezdxf").addHandler(logging.NullHandler())


def resolve_units(insunits, override, path=None) -> tuple[str, str, float]:
    """``(unit, source, metres_per_unit)`` from ``$INSUNITS`` and an override.

    Parameters
    ----------
    insunits : int or None
        The header's ``$INSUNITS`` (0 or unknown codes: unitless).
    override : str or None
        A key of :data:`UNITS` (``--units``).
    path : path-like, optional
        Named in the error.

    Raises
    ------
    InputError
        ``override`` is not a known unit.
    """
    if override is not None:
        if override not in UNITS:
            raise InputError(path, f"unknown --units {override!r} (choose one of "
                                   f"{', '.join(UNITS)})")
        return override, "--units", UNITS[override]
    if insunits in INSUNITS:
        name, scale = INSUNITS[insunits]
        return name, "$INSUNITS", scale
    return "m", "default", 1.0


def _recover(path: Path, reason: str):
    """Read a damaged (but complete) DXF with ``ezdxf.recover``: ``(doc, repairs)``.

    ``repairs`` maps each kind of fix the auditor made to its count; a file the
    auditor cannot repair is an :class:`InputError` naming the strict reader's reason.
    """
    from ezdxf import recover

    try:
        doc, auditor = recover.readfile(path)
    except Exception as exc:  # noqa: BLE001 -- ezdxf internals on malformed input
        raise InputError(path, f"not a valid DXF file: {reason} (recovery failed: "
                               f"{type(exc).__name__}: {exc})") from None
    if auditor.has_errors:
        first = auditor.errors[0].message
        raise InputError(path, f"not a valid DXF file: {reason} ({len(auditor.errors)} "
                               f"unrepairable error(s), first: {first})")
    repairs: dict = {}
    for fix in auditor.fixes:
        kind = " ".join(str(fix.message).split()[:6])
        repairs[kind] = repairs.get(kind, 0) + 1
    return doc, {"recovered": {"strict read failed": 1, **repairs}}


def read_document(path: Path):
    """``(doc, repairs)``: the ezdxf document of ``path`` or an :class:`InputError`.

    A file that ends early (no ``EOF`` marker) is "truncated"; a complete file
    the strict reader refuses is read again with ``ezdxf.recover``, and what
    was repaired is returned (``{}`` when the strict read succeeded).
    """
    import ezdxf

    if not path.exists():
        raise InputError(path, "no such file")
    if path.is_dir():
        raise InputError(path, "is a directory, not a file")
    try:
        with path.open("rb") as fh:
            head = fh.read(64)
            fh.seek(max(path.stat().st_size - 256, 0))
            tail = fh.read()
    except OSError as exc:
        raise InputError(path, f"cannot read: {exc.strerror or exc}") from None
    if not head.strip():
        raise InputError(path, "file is empty")
    complete = b"EOF" in tail
    try:
        doc = ezdxf.readfile(path)
    except ezdxf.DXFStructureError as exc:
        reason = str(exc).removeprefix("DXFStructureError: ")
        if not complete:
            raise InputError(path, f"truncated DXF file (no EOF marker at its end): "
                                   f"{reason}") from None
        return _recover(path, reason)
    except (OSError, UnicodeDecodeError):
        if complete:
            return _recover(path, "unreadable as ASCII or binary DXF")
        raise InputError(path, "not a DXF file (unreadable as ASCII or binary DXF)") from None
    except Exception as exc:  # ezdxf internals on malformed input: a user error
        if complete:
            return _recover(path, f"{type(exc).__name__}: {exc}")
        raise InputError(path, f"not a valid DXF file: {type(exc).__name__}: {exc}") from None
    if not complete:
        raise InputError(path, "truncated DXF file (no EOF marker at its end)")
    return doc, {}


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


def walk_modelspace(doc, path, tol: float, progress=None) -> Primitives:
    """The modelspace's segments (drawing units, curves within ``tol``), layers as valid text.

    Raises
    ------
    InputError
        A bad entity, or no line geometry at all (listing what was skipped).
    """
    try:
        prims = EntityWalker(doc).walk(doc.modelspace(), tol, progress)
    except BadEntity as exc:
        raise InputError(path, str(exc)) from None
    if not len(prims):
        kinds = sorted({s[0] for s in prims.skipped})
        listed = ", ".join(f"{k} {sum(s[0] == k for s in prims.skipped)}" for k in kinds)
        raise InputError(path, f"no line geometry in the modelspace (skipped: {listed or 'none'})")
    prims.layer = np.array([valid_text(n) for n in prims.layer.tolist()], dtype=object)
    return prims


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

