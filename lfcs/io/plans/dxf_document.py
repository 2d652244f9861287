"""A DXF file opened for lfcs: the document (damaged files recovered), its unit, its modelspace.

What the DXF plan reader (:mod:`lfcs.io.plans.dxf_reader`) and the layer inventory
(:mod:`lfcs.io.plans.layer_inventory`) both start from: :func:`read_document` opens a file
read-only with ezdxf (a truncated file refused, a damaged but complete one read again with
``ezdxf.recover``), :func:`resolve_units` gives the drawing unit (``$INSUNITS`` or
``--units``, metres per unit) and :func:`walk_modelspace` the modelspace's segments.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from lfcs.errors import InputError
from lfcs.io.files.textfile import valid_text
from lfcs.io.plans.dxf_entities import BadEntity, EntityWalker, Primitives
from lfcs.mapping.plausibility import UNITS  # units accepted by --units, metres per unit

__all__ = ["INSUNITS", "UNITS", "resolve_units", "read_document", "walk_modelspace"]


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
