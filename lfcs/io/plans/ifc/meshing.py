"""World-coordinate triangle meshes of IFC elements, from the ifcopenshell geometry kernel.

One kernel call per element (``ifcopenshell.geom.create_shape``, openings
subtracted, world coordinates, metres whatever the file's unit).  The kernel
runs the ``hybrid-cgal-simple-opencascade`` geometry library: CGAL's simple
kernel for the plain extrusions and face sets, Open CASCADE where it is needed
(booleans it cannot do); on the shared office storey this gives the same
triangles as Open CASCADE alone in about a third of the time.  Normals are not
computed and vertices are not welded (a section needs neither).

Each triangle keeps whether its surface style or material is **glass**
(:func:`glazed_triangles`): a style with ``Transparency`` > 0, or a style or
material named like glass ("glass", "glazing", "Glas", "Verglasung", "verre",
"vetro", "vidrio").  A glazed door is cut only where it is glass.
"""

from __future__ import annotations

import numpy as np

__all__ = ["mesh_elements", "mesh_with_glass", "glazed_triangles", "GEOMETRY_LIBRARY",
           "GLASS_WORDS"]

#: The ifcopenshell geometry library used (see the module docstring).
GEOMETRY_LIBRARY = "hybrid-cgal-simple-opencascade"
#: Words that mark a style or material as glass (case-insensitive, substrings).
GLASS_WORDS = ("glass", "glaz", "glas", "verre", "vitr", "vetro", "vidrio")


def _settings():
    import ifcopenshell.geom

    s = ifcopenshell.geom.settings()
    s.set("use-world-coords", True)
    s.set("no-normals", True)
    s.set("weld-vertices", False)
    return s


def _shape(settings, e):
    """The kernel's shape of ``e``, or ``None`` when it has no body it can mesh."""
    import ifcopenshell.geom

    if getattr(e, "Representation", None) is None:
        return None
    for library in (GEOMETRY_LIBRARY, "opencascade", None):
        try:
            if library is None:  # an ifcopenshell without a choice of library (0.7)
                return ifcopenshell.geom.create_shape(settings, e)
            return ifcopenshell.geom.create_shape(settings, e, geometry_library=library)
        except (RuntimeError, TypeError):  # no body this library can mesh / no such option
            continue
    return None


def _triangles(shape) -> np.ndarray:
    g = shape.geometry
    v = np.asarray(g.verts, float).reshape(-1, 3)
    f = np.asarray(g.faces, int).reshape(-1, 3)
    return v[f]


def _is_glass_style(material, file) -> bool:
    """A kernel material (a surface style) that is transparent or named like glass."""
    if float(getattr(material, "transparency", 0.0) or 0.0) > 0.0:
        return True
    name = str(getattr(material, "name", "") or "")
    return _glass_name([name] + _style_names(file, name))


def _glass_name(names) -> bool:
    return any(w in str(n).lower() for n in names for w in GLASS_WORDS)


def _style_names(file, name: str) -> list[str]:
    """Names of the style entity behind a kernel material ("IfcSurfaceStyleRendering-17448")
    and of the entities that use it (its ``IfcSurfaceStyle``, e.g. "Glas")."""
    step = name.rsplit("-", 1)[-1]
    if file is None or not step.isdigit():
        return []
    try:
        ent = file.by_id(int(step))
        users = list(file.get_inverse(ent))
    except RuntimeError:
        return []
    return [str(getattr(x, "Name", "") or "") for x in [ent, *users]]


def _element_is_glass(e) -> bool:
    """The element's own material (``IfcRelAssociatesMaterial``) is named like glass."""
    import ifcopenshell.util.element as ue

    mat = ue.get_material(e)
    names = [getattr(mat, "Name", None)]
    names += [getattr(m, "Name", None) for m in ue.get_materials(e)] if mat is not None else []
    return _glass_name(n for n in names if n)


def glazed_triangles(shape, file=None, element=None) -> np.ndarray:
    """Per triangle of ``shape``: whether it is glass (bool, shape (T,)).

    A triangle is glass when its surface style is transparent or named like
    glass.  A triangle without a style of its own (the kernel's default
    material, named after the class: "IfcDoor") is glass when ``element``'s
    own material is named like glass ("Float glass").
    """
    g = shape.geometry
    ids = np.asarray(g.material_ids, int)
    n = len(np.asarray(g.faces)) // 3
    materials = list(g.materials)
    styled = len(ids) == n and len(materials)
    if not styled or (ids < 0).any() or any(_is_default(m) for m in materials):
        own = element is not None and _element_is_glass(element)  # only when needed
    else:
        own = False
    if not styled:
        return np.full(n, own)
    glass = np.array([_is_glass_style(m, file) or (own and _is_default(m))
                      for m in materials], bool)
    return np.where(ids >= 0, glass[np.clip(ids, 0, len(glass) - 1)], own)


def _is_default(material) -> bool:
    """The kernel's default material (named after a class, not after a style entity)."""
    name = str(getattr(material, "name", "") or "")
    return not name.rsplit("-", 1)[-1].isdigit()


def mesh_with_glass(elements, file=None, glass_of=None):
    """``(element, triangles (T, 3, 3), glass (T,) bool)`` per element with a body, metres.

    Parameters
    ----------
    elements : iterable of ifcopenshell entities
    file : ifcopenshell.file, optional
        The model, to read the names of the styles behind the kernel's materials.
    glass_of : callable, optional
        ``glass_of(element) -> bool``: whether to look for glass in that
        element (default: every element); the others get all ``False``.
    """
    settings, out = _settings(), []
    for e in elements:
        shape = _shape(settings, e)
        if shape is None:
            continue
        tri = _triangles(shape)
        if not len(tri):
            continue
        look = glass_of is None or glass_of(e)
        out.append((e, tri, glazed_triangles(shape, file, e) if look else
                    np.zeros(len(tri), bool)))
    return out


def mesh_elements(elements, path=None):
    """World-coordinate triangles of each element, metres (the kernel converts units).

    Returns a list of ``(element, triangles (T, 3, 3))``; elements without a
    body are left out.
    """
    return [(e, tri) for e, tri, _ in mesh_with_glass(elements, glass_of=lambda _: False)]
