"""``lfcs audit --area FILE.geojson``: a user's own area, read at the file boundary.

The file is a GeoJSON ``Polygon`` or ``MultiPolygon`` geometry, a ``Feature``
of one, or a ``FeatureCollection`` of such features (as QGIS or geojson.io
save them), in **map coordinates** (metres; no reprojection: a ``crs``
member is ignored).  Holes are allowed.  Every coordinate must be finite and
within :data:`lfcs.limits.MAX_COORDINATE`, the vertices at most the
``area_vertices`` limit, and the union a valid polygon of positive area;
otherwise :class:`lfcs.errors.InputError` with one line naming the file.
"""

from __future__ import annotations

from typing import Annotated, Literal, Optional, Union

import numpy as np
import shapely
from pydantic import Field, ValidationError

from lfcs.errors import InputError
from lfcs.limits import check_extent, check_limit
from lfcs.models import StrictModel

__all__ = ["AreaFileModel", "read_area"]

Position = Annotated[list[float], Field(min_length=2, max_length=3)]
Ring = Annotated[list[Position], Field(min_length=4)]


class _Geo(StrictModel):
    bbox: Optional[list[float]] = None


class PolygonModel(_Geo):
    """A GeoJSON Polygon: the exterior ring, then the holes."""

    type: Literal["Polygon"]
    coordinates: Annotated[list[Ring], Field(min_length=1)]


class MultiPolygonModel(_Geo):
    """A GeoJSON MultiPolygon."""

    type: Literal["MultiPolygon"]
    coordinates: Annotated[list[Annotated[list[Ring], Field(min_length=1)]], Field(min_length=1)]


Geometry = Annotated[Union[PolygonModel, MultiPolygonModel], Field(discriminator="type")]


class FeatureModel(_Geo):
    """A GeoJSON Feature of a (multi)polygon."""

    type: Literal["Feature"]
    geometry: Geometry
    properties: Optional[dict] = None
    id: Optional[Union[str, int]] = None


class FeatureCollectionModel(_Geo):
    """A GeoJSON FeatureCollection (``name`` and ``crs`` as QGIS writes them)."""

    type: Literal["FeatureCollection"]
    features: Annotated[list[FeatureModel], Field(min_length=1)]
    name: Optional[str] = None
    crs: Optional[dict] = None


class AreaFileModel(StrictModel):
    """The ``--area`` file: one of the four GeoJSON objects above."""

    root: Annotated[Union[PolygonModel, MultiPolygonModel, FeatureModel, FeatureCollectionModel],
                    Field(discriminator="type")]


def _polygons(geometry) -> list:
    polys = ([geometry.coordinates] if geometry.type == "Polygon" else geometry.coordinates)
    return [shapely.Polygon(np.asarray(rings[0])[:, :2], [np.asarray(r)[:, :2] for r in rings[1:]])
            for rings in polys]


def _geometries(root) -> list:
    if root.type == "FeatureCollection":
        return [f.geometry for f in root.features]
    return [root.geometry] if root.type == "Feature" else [root]


def read_area(path):
    """The area of a GeoJSON file as one shapely (multi)polygon, metres.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    shapely.Geometry
    """
    from lfcs.io.files.jsonfile import load_json
    from lfcs.models import format_validation_error

    data = load_json(path)
    if not isinstance(data, dict) or "type" not in data:
        raise InputError(path, "not a GeoJSON object (expected a Polygon, MultiPolygon, "
                               "Feature or FeatureCollection)")
    try:
        root = AreaFileModel.model_validate({"root": data}).root
    except ValidationError as exc:
        raise InputError(path, "not a GeoJSON polygon area: "
                         + format_validation_error(exc).replace("root.", "", 1)) from None
    polygons = [p for g in _geometries(root) for p in _polygons(g)]
    points = np.concatenate([shapely.get_coordinates(p) for p in polygons])
    check_limit(path, "area_vertices", len(points))
    check_extent(path, points)
    for i, p in enumerate(polygons):
        if not shapely.is_valid(p):
            raise InputError(path, f"polygon {i + 1} is not valid: {shapely.is_valid_reason(p)}")
    area = shapely.union_all(polygons)
    if not shapely.area(area) > 0:
        raise InputError(path, "the area is empty (zero square metres)")
    return area
