"""Hand-made IFC models for the tests, written with ifcopenshell's API (no shared data).

Every element is a box (``add_wall_representation``: length along local x,
thickness along local y, height along z) placed by a 4x4 matrix.
"""

from __future__ import annotations

import numpy as np


def _api():
    import ifcopenshell
    import ifcopenshell.api
    import ifcopenshell.api.aggregate  # noqa: F401  (the API's modules load on import)
    import ifcopenshell.api.context  # noqa: F401
    import ifcopenshell.api.feature  # noqa: F401
    import ifcopenshell.api.geometry  # noqa: F401
    import ifcopenshell.api.project  # noqa: F401
    import ifcopenshell.api.root  # noqa: F401
    import ifcopenshell.api.spatial  # noqa: F401
    import ifcopenshell.api.unit  # noqa: F401

    return ifcopenshell, ifcopenshell.api


class ModelBuilder:
    """A project with one site and building, storeys, and box elements."""

    def __init__(self, schema: str = "IFC4"):
        ifcopenshell, api = _api()
        self.api = api
        self.f = ifcopenshell.api.project.create_file(version=schema)
        project = api.root.create_entity(self.f, ifc_class="IfcProject", name="test")
        api.unit.assign_unit(self.f)  # millimetres: the reader must scale
        model = api.context.add_context(self.f, context_type="Model")
        self.body = api.context.add_context(self.f, context_type="Model", context_identifier="Body",
                                            target_view="MODEL_VIEW", parent=model)
        site = api.root.create_entity(self.f, ifc_class="IfcSite", name="site")
        self.building = api.root.create_entity(self.f, ifc_class="IfcBuilding", name="b")
        api.aggregate.assign_object(self.f, products=[site], relating_object=project)
        api.aggregate.assign_object(self.f, products=[self.building], relating_object=site)
        self.storeys = []

    def storey(self, name: str, elevation: float):
        st = self.api.root.create_entity(self.f, ifc_class="IfcBuildingStorey", name=name)
        import ifcopenshell.util.unit

        # Elevation is in the project's unit (millimetres here); the API's geometry is SI.
        st.Elevation = elevation / ifcopenshell.util.unit.calculate_unit_scale(self.f)
        self.api.geometry.edit_object_placement(self.f, product=st,
                                                matrix=_matrix(0, 0, elevation, 0))
        self.api.aggregate.assign_object(self.f, products=[st], relating_object=self.building)
        self.storeys.append(st)
        return st

    def box(self, ifc_class, storey, x, y, z, length, thickness, height, angle=0.0, name=None):
        """A box element from (x, y, z) along ``angle``; contained in ``storey``."""
        api = self.api
        e = api.root.create_entity(self.f, ifc_class=ifc_class, name=name or ifc_class)
        rep = api.geometry.add_wall_representation(self.f, context=self.body, length=length,
                                                   height=height, thickness=thickness)
        api.geometry.assign_representation(self.f, product=e, representation=rep)
        api.geometry.edit_object_placement(self.f, product=e, matrix=_matrix(x, y, z, angle))
        if storey is not None:
            api.spatial.assign_container(self.f, products=[e], relating_structure=storey)
        return e

    def opening(self, wall, x, y, z, length, thickness, height, filling=None):
        """A void through ``wall`` (box in world coordinates), optionally filled."""
        o = self.box("IfcOpeningElement", None, x, y, z, length, thickness, height)
        self.api.feature.add_feature(self.f, feature=o, element=wall)
        if filling is not None:
            self.api.feature.add_filling(self.f, opening=o, element=filling)
        return o

    def write(self, path):
        self.f.write(str(path))
        return path


def _matrix(x, y, z, angle):
    m = np.eye(4)
    c, s = np.cos(angle), np.sin(angle)
    m[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    m[:3, 3] = [x, y, z]
    return m


def room_model(path, schema="IFC4"):
    """A 6 x 4 m room (walls 0.2 m, 3 m high) with a door (0-2.1 m) in the south wall
    at x 1-2 m and a window (0.9-2.1 m) in the north wall at x 3-5 m; a 0.3 m
    column at (4.5, 1.5); a wall from (-3, -2) to (-1, -2) through two storeys (0-6 m)
    referenced by the upper storey; a curtain wall (one glass plate) closing the east side;
    the room as an IfcSpace "LAB" (0.2-5.98 x 0.2-3.8 m) aggregated under the ground storey."""
    b = ModelBuilder(schema)
    g, up = b.storey("Ground", 0.0), b.storey("Upper", 3.0)
    south = b.box("IfcWall", g, 0, 0, 0, 6, 0.2, 3, name="south")
    north = b.box("IfcWall", g, 0, 3.8, 0, 6, 0.2, 3, name="north")
    b.box("IfcWall", g, 0, 0.2, 0, 0.2, 3.6, 3, name="west")  # thickness along y: 0.2..3.8
    door = b.box("IfcDoor", g, 1, 0, 0, 1, 0.2, 2.1, name="door")
    b.opening(south, 1, -0.1, 0, 1, 0.4, 2.1, filling=door)
    window = b.box("IfcWindow", g, 3, 3.85, 0.9, 2, 0.1, 1.2, name="window")
    b.opening(north, 3, 3.7, 0.9, 2, 0.4, 1.2, filling=window)
    b.box("IfcColumn", g, 4.35, 1.35, 0, 0.3, 0.3, 3, name="column")
    tall = b.box("IfcWall", g, -3, -2, 0, 2, 0.2, 6, name="tall")
    b.api.spatial.reference_structure(b.f, products=[tall], relating_structure=up)
    cw = b.api.root.create_entity(b.f, ifc_class="IfcCurtainWall", name="cw")
    b.api.spatial.assign_container(b.f, products=[cw], relating_structure=g)
    plate = b.box("IfcPlate", None, 6.0, 0.2, 0, 3.6, 0.02, 3, angle=np.pi / 2, name="pane")
    b.api.aggregate.assign_object(b.f, products=[plate], relating_object=cw)
    space = b.box("IfcSpace", None, 0.2, 0.2, 0, 5.78, 3.6, 3, name="101")
    space.LongName = "LAB"
    b.api.aggregate.assign_object(b.f, products=[space], relating_object=g)
    return b.write(path)


def _solid(f, scale, x0, y0, z0, lx, ly, lz):
    """An extruded box item ``[x0, x0+lx] x [y0, y0+ly] x [z0, z0+lz]`` (metres) in file units."""
    centre = f.createIfcCartesianPoint(((x0 + lx / 2) / scale, (y0 + ly / 2) / scale))
    profile = f.createIfcRectangleProfileDef("AREA", None, f.createIfcAxis2Placement2D(centre),
                                             lx / scale, ly / scale)
    at = f.createIfcAxis2Placement3D(f.createIfcCartesianPoint((0.0, 0.0, z0 / scale)))
    return f.createIfcExtrudedAreaSolid(profile, at, f.createIfcDirection((0.0, 0.0, 1.0)),
                                        lz / scale)


def glazed_door_model(path, schema="IFC4"):
    """A 9 m wall (0.2 m thick, 3 m high) with four doors 0-2.1 m high in openings:

    * x 1-2.8: a glazed door: an opaque kick plate 0-0.4 m, a glass pane 0.4-1.9 m
      (surface style "Pane", transparency 0.9) and an opaque top rail 1.9-2.1 m;
    * x 3.5-4.5: a plain door (one opaque leaf);
    * x 5.5-6.5: a door whose leaf has the material "Float glass" and no style;
    * x 7.5-8.5: a door whose leaf has an opaque style named "Glazing".
    """
    import ifcopenshell.api.material  # noqa: F401
    import ifcopenshell.api.style  # noqa: F401
    import ifcopenshell.util.unit

    b = ModelBuilder(schema)
    f, api = b.f, b.api
    scale = ifcopenshell.util.unit.calculate_unit_scale(f)
    g = b.storey("Ground", 0.0)
    wall = b.box("IfcWall", g, 0, 0, 0, 9, 0.2, 3, name="wall")
    glazed = api.root.create_entity(f, ifc_class="IfcDoor", name="glazed")
    items = [_solid(f, scale, 1, 0.05, z0, 1.8, 0.1, lz) for z0, lz in
             ((0.0, 0.4), (0.4, 1.5), (1.9, 0.2))]
    rep = f.createIfcShapeRepresentation(b.body, "Body", "SweptSolid", items)
    api.geometry.assign_representation(f, product=glazed, representation=rep)
    api.geometry.edit_object_placement(f, product=glazed, matrix=np.eye(4))
    api.spatial.assign_container(f, products=[glazed], relating_structure=g)
    style = api.style.add_style(f, name="Pane")
    api.style.add_surface_style(f, style=style, ifc_class="IfcSurfaceStyleShading", attributes={
        "SurfaceColour": {"Name": None, "Red": 0.6, "Green": 0.8, "Blue": 0.9},
        "Transparency": 0.9})
    api.style.assign_item_style(f, item=items[1], style=style)
    b.opening(wall, 1, -0.1, 0, 1.8, 0.4, 2.1, filling=glazed)
    plain = b.box("IfcDoor", g, 3.5, 0.05, 0, 1, 0.1, 2.1, name="plain")
    b.opening(wall, 3.5, -0.1, 0, 1, 0.4, 2.1, filling=plain)
    glass = b.box("IfcDoor", g, 5.5, 0.05, 0, 1, 0.1, 2.1, name="all glass")
    b.opening(wall, 5.5, -0.1, 0, 1, 0.4, 2.1, filling=glass)
    mat = api.material.add_material(f, name="Float glass")
    api.material.assign_material(f, products=[glass], material=mat)
    named = b.box("IfcDoor", g, 7.5, 0.05, 0, 1, 0.1, 2.1, name="named glazing")
    b.opening(wall, 7.5, -0.1, 0, 1, 0.4, 2.1, filling=named)
    style = api.style.add_style(f, name="Glazing")
    api.style.add_surface_style(f, style=style, ifc_class="IfcSurfaceStyleShading", attributes={
        "SurfaceColour": {"Name": None, "Red": 0.5, "Green": 0.5, "Blue": 0.5}})
    api.style.assign_representation_styles(f, shape_representation=named.Representation
                                           .Representations[0], styles=[style])
    return b.write(path)
