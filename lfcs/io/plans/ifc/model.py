"""An IFC model's structure: schema, length unit, storeys, elements per storey.

Needs ``ifcopenshell`` (the optional extra ``lfcs[ifc]``); without it every
call raises a one-line :class:`~lfcs.errors.InputError` naming the extra.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from lfcs.errors import InputError

__all__ = ["Storey", "IfcModel", "open_model", "require_ifcopenshell", "find_storey", "summary",
           "SCHEMAS"]

#: Schemas read.
SCHEMAS = ("IFC2X3", "IFC4", "IFC4X3")

ROOF_WORDS = ("roof", "toit", "tetto")
MISSING = ("reading IFC needs ifcopenshell, the optional extra: pip install 'lfcs[ifc]'")


def require_ifcopenshell(path=None):
    """``ifcopenshell``, or :class:`InputError` naming the extra ``lfcs[ifc]``."""
    try:
        import ifcopenshell
        import ifcopenshell.geom  # noqa: F401  (the geometry kernel)
    except ImportError:
        raise InputError(path, MISSING) from None
    return ifcopenshell


@dataclass
class Storey:
    """One ``IfcBuildingStorey``.

    Attributes
    ----------
    name : str
    elevation : float
        Floor elevation, metres (``Elevation`` scaled by the length unit).
    top : float or None
        Elevation of the next storey up, metres (``None`` for the top one).
    kind : str
        ``"foundation"`` (below 0 and below the lowest storey at >= 0),
        ``"roof"`` (the top storey, named like a roof: "Roof", "Dach", "Toit"; a
        "Dachgeschoss" is an attic storey) or ``"storey"``.
    entity : object
        The ifcopenshell entity.
    """

    name: str
    elevation: float
    top: float | None
    kind: str
    entity: object = field(repr=False)


@dataclass
class IfcModel:
    """An opened model: ``file`` (ifcopenshell), ``schema``, ``unit`` (metres per unit)."""

    path: Path
    file: object = field(repr=False)
    schema: str
    unit: float
    unit_name: str
    storeys: list

    def elements(self, storey: Storey) -> list:
        """Products contained in or referenced by ``storey`` (multi-storey elements too)."""
        out = {}
        rels = []
        for ent in [storey.entity] + self.spaces(storey):  # furniture may sit in a space
            rels += list(getattr(ent, "ContainsElements", ()) or ())
            rels += list(getattr(ent, "ReferencesElements", ()) or ())
        for rel in rels:
            for e in rel.RelatedElements:
                out[e.id()] = e
                for part in _parts(e):
                    out[part.id()] = part
        return list(out.values())

    def spaces(self, storey: Storey) -> list:
        """``IfcSpace`` entities aggregated under ``storey`` (recursively)."""
        stack, out = [storey.entity], []
        while stack:
            e = stack.pop()
            for rel in getattr(e, "IsDecomposedBy", ()) or ():
                for child in rel.RelatedObjects:
                    if child.is_a("IfcSpace"):
                        out.append(child)
                    stack.append(child)
        return out

    def counts(self) -> dict:
        """Element counts by class (subtypes folded: IfcWallStandardCase -> IfcWall)."""
        names = ("IfcWall", "IfcColumn", "IfcDoor", "IfcWindow", "IfcCurtainWall", "IfcSlab",
                 "IfcSpace", "IfcRailing", "IfcFurnishingElement", "IfcCovering")
        out = {}
        for n in names:
            try:
                out[n] = len(self.file.by_type(n))
            except RuntimeError:  # not in this schema
                continue
        return out


def _parts(e) -> list:
    """Aggregated parts (curtain-wall plates and members, stair flights...)."""
    out = []
    for rel in getattr(e, "IsDecomposedBy", ()) or ():
        for child in rel.RelatedObjects:
            out.append(child)
            out.extend(_parts(child))
    return out


def _unit(f) -> tuple[float, str]:
    import ifcopenshell.util.unit as uu

    scale = float(uu.calculate_unit_scale(f))
    names = {1.0: "metre", 0.001: "millimetre", 0.01: "centimetre", 0.3048: "foot",
             0.0254: "inch"}
    return scale, next((v for k, v in names.items() if abs(k - scale) < 1e-9), f"{scale:g} m")


def _storeys(f, scale) -> list:
    ents = sorted(f.by_type("IfcBuildingStorey"), key=lambda s: float(s.Elevation or 0.0))
    elev = [float(s.Elevation or 0.0) * scale for s in ents]
    out = []
    first_ground = next((i for i, z in enumerate(elev) if z >= -1e-6), 0)
    for i, (s, z) in enumerate(zip(ents, elev)):
        top = elev[i + 1] if i + 1 < len(ents) else None
        name = str(s.Name or f"#{s.id()}")
        kind = "storey"
        if i < first_ground:
            kind = "foundation"
        elif top is None and i > 0 and any(w in name.lower() for w in ROOF_WORDS):
            kind = "roof"
        out.append(Storey(name, z, top, kind, s))
    return out


def _check_complete(path: Path) -> None:
    """A STEP file ends with ``END-ISO-10303-21;``: a truncated one is refused, not half read."""
    try:
        with open(path, "rb") as fh:
            fh.seek(0, 2)
            size = fh.tell()
            fh.seek(max(size - 512, 0))
            tail = fh.read().rstrip()
    except OSError as exc:
        raise InputError(path, f"cannot read ({exc.strerror or exc})") from None
    if not tail.upper().endswith(b"END-ISO-10303-21;"):
        raise InputError(path, "truncated or not an IFC-SPF file (no END-ISO-10303-21; at the "
                               "end)")


def open_model(path) -> IfcModel:
    """Open an IFC file, or :class:`InputError` naming it (missing, truncated, wrong schema)."""
    ifcopenshell = require_ifcopenshell(path)
    path = Path(path)
    _check_complete(path)
    try:
        f = ifcopenshell.open(str(path))
    except (OSError, RuntimeError, ValueError, SyntaxError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(path, f"not a readable IFC file ({first[:160]})") from None
    except Exception as exc:  # ifcopenshell raises its own parse error types
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(path, f"not a readable IFC file ({first[:160]})") from None
    schema = str(f.schema).upper()
    if not any(schema.startswith(s) for s in SCHEMAS):
        raise InputError(path, f"IFC schema {schema} is not read (use {', '.join(SCHEMAS)})")
    scale, unit_name = _unit(f)
    storeys = _storeys(f, scale)
    if not storeys:
        raise InputError(path, "the model has no IfcBuildingStorey")
    return IfcModel(path, f, schema, scale, unit_name, storeys)


def find_storey(model: IfcModel, which: str | None) -> Storey:
    """The storey named ``which`` (case-insensitive) or at index ``which``.

    ``None`` picks the lowest storey that is not a foundation.
    """
    st = model.storeys
    if which is None:
        return next((s for s in st if s.kind != "foundation"), st[0])
    text = str(which).strip()
    by_name = [s for s in st if s.name.lower() == text.lower()]
    if by_name:
        return by_name[0]
    try:
        i = int(text)
    except ValueError:
        i = None
    if i is not None and -len(st) <= i < len(st):
        return st[i]
    names = ", ".join(f"{k}: {s.name}" for k, s in enumerate(st))
    raise InputError(model.path, f"no storey {text!r} (storeys: {names})")


def summary(model: IfcModel) -> str:
    """One line: schema, unit, storeys with elevations and element counts."""
    st = "; ".join(f"{s.name} {s.elevation:.3f} m" + (f" ({s.kind})" if s.kind != "storey" else "")
                   for s in model.storeys)
    counts = ", ".join(f"{k[3:]} {v}" for k, v in model.counts().items() if v)
    return f"{model.schema}, unit {model.unit_name}, storeys: {st}; elements: {counts}"


