"""Plan readers: DXF, segments JSON, area polygons, IFC building models."""
