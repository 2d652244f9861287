"""Rasterization of a line map at a height into an occupancy grid (pure).

The grid is what a ROS ``map_server`` / nav2 AMCL expects: square cells of
``resolution`` metres, an ``origin`` (the map-frame position of the lower-left
corner of cell ``[0, 0]``) and a value per cell.  Row 0 is the *bottom* row
(lowest y); :mod:`lfcs.io.maps.rosmap` flips it when writing the image.

Without ``inside`` every cell no face crosses is free (a localization map).
With ``inside`` (the building's inside, e.g. from
:func:`lfcs.audit.envelope.building_region`), or ``door_gap`` (the same
closing done on the grid, :func:`closed_inside`), the grid is one a planner
can use: cells whose centre is outside it are unknown, cells inside it free,
except the cells of ``solids`` (wall bodies, pillars) and those whose centre
is behind its nearest face (:func:`lfcs.mapping.regions.behind_faces`: the
inside of a thick wall), which are occupied with the cells faces cross, and
those in front of outer faces only (:func:`lfcs.mapping.regions.outside_faces`:
the sliver the closing leaves at an outer corner), which are unknown.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfcs.geometry import segment_lengths
from lfcs.limits import limit, limit_message
from lfcs.mapping.regions import behind_faces, nearest_faces, outside_faces

__all__ = ["OccupancyGrid", "rasterize", "closed_inside", "OCCUPIED", "FREE", "UNKNOWN",
           "MAX_CELLS"]

#: Cell values (ROS ``nav_msgs/OccupancyGrid`` convention).
OCCUPIED, FREE, UNKNOWN = 100, 0, -1
#: Largest grid :func:`rasterize` builds (cells).
MAX_CELLS = 100_000_000


@dataclass(frozen=True)
class OccupancyGrid:
    """An occupancy grid in the map frame.

    Attributes
    ----------
    data : ndarray of int8, shape (H, W)
        :data:`OCCUPIED`, :data:`FREE` or :data:`UNKNOWN`; ``data[0]`` is the
        bottom row.
    resolution : float
        Cell size, metres.
    origin : tuple of float
        ``(x, y)`` of the lower-left corner of ``data[0, 0]``, metres.
    """

    data: np.ndarray
    resolution: float
    origin: tuple

    @property
    def shape(self):
        """``(H, W)``, cells."""
        return self.data.shape

    def cell_of(self, points):
        """``(row, col)`` integer indices of map points (N, 2) -> (N, 2)."""
        p = np.asarray(points, float).reshape(-1, 2)
        col = np.floor((p[:, 0] - self.origin[0]) / self.resolution).astype(int)
        row = np.floor((p[:, 1] - self.origin[1]) / self.resolution).astype(int)
        return np.column_stack([row, col])


def _sample_segments(start, end, step):
    """Points every ``step`` metres along each segment, endpoints included."""
    length = segment_lengths(start, end)
    count = np.maximum(np.ceil(length / step).astype(int), 1) + 1
    seg = np.repeat(np.arange(len(start)), count)
    first = np.repeat(np.cumsum(count) - count, count)
    t = (np.arange(count.sum()) - first) / (count[seg] - 1)
    return start[seg] + t[:, None] * (end[seg] - start[seg])


def rasterize(linemap, *, resolution: float, height: float | None = None,
              margin: float = 1.0, include_transparent: bool = False, inside=None,
              solids=None, door_gap: float | None = None) -> OccupancyGrid:
    """Occupancy grid of the faces a laser at ``height`` sees.

    Parameters
    ----------
    linemap : LineMap
        Metres.
    resolution : float
        Cell size, metres (> 0).
    height : float, optional
        Scanning-plane height, metres; ``None`` keeps every face.
    margin : float
        Border around the map's extents, metres.
    include_transparent : bool
        Mark glass as occupied (a laser sees through it, a robot cannot drive
        through it).
    inside : shapely.Geometry, optional
        The building's inside, metres: cells outside it are unknown.
    solids : shapely.Geometry, optional
        Bodies (wall poche, pillars) whose cells are occupied, metres.
    door_gap : float, optional
        Without ``inside``: the inside is found on the grid itself
        (:func:`closed_inside` of the faces at every height), metres.

    Returns
    -------
    OccupancyGrid
        Cells crossed by a face are :data:`OCCUPIED`; the others are
        :data:`FREE` (see the module notes for ``inside`` and ``solids``).

    Raises
    ------
    ValueError
        Non-positive resolution, an empty map, or more than :data:`MAX_CELLS`.
    """
    if not resolution > 0:
        raise ValueError(f"resolution must be > 0 m, not {resolution}")
    faces = linemap if height is None else linemap.at_height(height)
    if not include_transparent:
        faces = faces.select(~faces.transparent)
    if not len(faces):
        raise ValueError("no opaque map line" + (f" at height {height:g} m" if height is not None
                                                 else ""))
    planner = inside is not None or door_gap is not None
    grid = _empty_grid(faces, resolution, margin, UNKNOWN if planner else FREE)
    if inside is not None:
        _classify(grid, _contains(inside), solids, faces)
    elif door_gap is not None:
        _classify(grid, _mask_lookup(grid, closed_inside(grid, linemap, door_gap)), solids, faces)
    _draw(grid, grid.data, faces, OCCUPIED)
    return grid


def _draw(grid: OccupancyGrid, data: np.ndarray, faces, value) -> None:
    """Set ``value`` in the cells of ``data`` (the grid's shape) that the faces cross."""
    rows, width = grid.shape
    step = 0.5 * grid.resolution
    for part in _batches(faces.start, faces.end, step):
        cells = grid.cell_of(_sample_segments(faces.start[part], faces.end[part], step))
        data[np.clip(cells[:, 0], 0, rows - 1), np.clip(cells[:, 1], 0, width - 1)] = value


def _empty_grid(faces, resolution: float, margin: float, value: int) -> OccupancyGrid:
    """The grid covering ``faces`` plus ``margin``, every cell ``value`` (size limit checked)."""
    xmin, ymin, xmax, ymax = faces.extents()
    origin = (xmin - margin, ymin - margin)
    width = np.ceil((xmax - xmin + 2 * margin) / resolution) + 1  # floats: may overflow to inf
    rows = np.ceil((ymax - ymin + 2 * margin) / resolution) + 1
    if not width * rows <= limit("grid_cells"):
        cells = int(width * rows) if np.isfinite(width * rows) else float(width * rows)
        raise ValueError(f"a {width:.3g} x {rows:.3g} grid is too large: "
                         + limit_message("grid_cells", cells, "or a coarser --resolution"))
    data = np.full((int(rows), int(width)), value, np.int8)
    return OccupancyGrid(data, float(resolution), (float(origin[0]), float(origin[1])))


def _contains(region):
    """``contains(x, y)`` of a shapely region (prepared)."""
    import shapely

    shapely.prepare(region)
    return lambda x, y: shapely.contains_xy(region, x, y)


def _mask_lookup(grid: OccupancyGrid, mask: np.ndarray):
    """``contains(x, y)``: whether the cell of the grid holding each point is set in ``mask``."""
    def contains(x, y):
        cells = grid.cell_of(np.column_stack([np.ravel(x), np.ravel(y)]))
        ok = ((cells >= 0) & (cells < np.array(mask.shape))).all(axis=1)
        out = np.zeros(len(cells), bool)
        out[ok] = mask[cells[ok, 0], cells[ok, 1]]
        return out.reshape(np.shape(x))
    return contains


def closed_inside(grid: OccupancyGrid, linemap, door_gap: float) -> np.ndarray:
    """The cells a disc of diameter ``door_gap`` from beyond the grid cannot reach, (H, W) bool.

    The raster form of :func:`lfcs.audit.envelope.enclosed_region`, for a
    grid of any size in time and memory linear in its cells: the faces of
    ``linemap`` (every height, glass included) are drawn, the disc's centre
    may go where the Euclidean distance transform exceeds its radius, what
    it reaches from the border (4-connected) is flooded, and its trace
    (cells within the radius of a reached centre) is outdoors.  Enclosed
    parts smaller than ``(door_gap / 2)^2`` are outdoors too (as for the
    vector form).
    """
    from scipy import ndimage

    walls = np.zeros(grid.shape, bool)
    _draw(grid, walls, linemap, True)
    r = 0.5 * door_gap / grid.resolution  # cells
    pad = int(np.ceil(r)) + 2
    free = ~np.pad(walls, pad)
    centres = ndimage.distance_transform_edt(free) > r if r > 0 else free
    labels, _ = ndimage.label(centres)
    border = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    reached = np.isin(labels, border[border > 0])
    trace = ndimage.distance_transform_edt(~reached) <= r if r > 0 else reached
    inside = ~trace[pad:-pad, pad:-pad]
    parts, count = ndimage.label(inside)
    small = np.bincount(parts.ravel(), minlength=count + 1) < r * r  # cells, as r
    small[0] = False
    return inside & ~small[parts]


def _classify(grid: OccupancyGrid, contains, solids, faces, chunk: int = 1_000_000) -> None:
    """Free the cells whose centre is inside; occupy those in solids or behind a face; leave
    those in front of outer faces only (an outer corner's sliver) unknown."""
    import shapely

    rows, width = grid.shape
    if solids is not None:
        shapely.prepare(solids)
    xs = grid.origin[0] + (np.arange(width) + 0.5) * grid.resolution
    step = max(chunk // max(width, 1), 1)
    for r0 in range(0, rows, step):
        ys = grid.origin[1] + (np.arange(r0, min(r0 + step, rows)) + 0.5) * grid.resolution
        x, y = np.meshgrid(xs, ys)
        block = grid.data[r0:r0 + len(ys)]
        free = contains(x, y)
        points = np.column_stack([x[free], y[free]])
        nearest = nearest_faces(faces, points)
        wall = behind_faces(faces, points, nearest=nearest)
        if solids is not None and not shapely.is_empty(solids):
            wall |= shapely.contains_xy(solids, points[:, 0], points[:, 1])
        value = np.where(wall, OCCUPIED, FREE)
        value[~wall & outside_faces(faces, points, contains, nearest=nearest)] = UNKNOWN  # an outer corner's sliver
        block[free] = value


def _batches(start, end, step, points: int = 1_000_000):
    """Slices of the segments whose samples number about ``points`` each (bounded memory)."""
    count = np.maximum(np.ceil(segment_lengths(start, end) / step), 1) + 1
    total = np.cumsum(count)
    k = 0
    while k < len(start):
        stop = max(int(np.searchsorted(total, total[k] - count[k] + points, side="right")), k + 1)
        yield slice(k, stop)
        k = stop
