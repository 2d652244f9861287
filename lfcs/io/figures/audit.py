"""The observability heatmap of ``lfcs audit --png``."""

from __future__ import annotations

import math

import numpy as np

from lfcs.io.figures import pyplot, save_figure
from lfcs.io.figures.maps import draw_map

__all__ = ["write_heatmap", "draw_cells", "cell_image"]



def cell_image(cells, values, resolution):
    """Cells on their grid as an image (NaN outside) and its extent.

    Parameters
    ----------
    cells : ndarray, shape (C, 2)
        Cell centres, metres.
    values : ndarray, shape (C,)
    resolution : float
        Pixel side, metres (cells sharing a pixel: the last one is shown).

    Returns
    -------
    image : ndarray, shape (rows, columns)
    extent : tuple
        ``(x0, x1, y0, y1)``, metres, for ``imshow``.
    """
    ij = np.round(cells / resolution - 0.5).astype(np.int64)
    lo = ij.min(axis=0)
    shape = tuple((ij.max(axis=0) - lo + 1)[::-1])
    image = np.full(shape, np.nan)
    image[ij[:, 1] - lo[1], ij[:, 0] - lo[0]] = values
    x0, y0 = lo * resolution
    extent = (x0, x0 + shape[1] * resolution, y0, y0 + shape[0] * resolution)
    return image, extent


def _ticks(cells, direction, resolution, max_ticks: int = 2500):
    """Short segments along the weak direction on a thinned subset of cells."""
    ok = np.isfinite(direction)
    pts, ang = cells[ok], direction[ok]
    if len(pts) > max_ticks:
        stride = math.ceil(math.sqrt(len(pts) / max_ticks))
        ij = np.round(pts / resolution - 0.5).astype(np.int64)
        keep = (ij[:, 0] % stride == 0) & (ij[:, 1] % stride == 0)
        pts, ang = pts[keep], ang[keep]
        resolution *= stride
    half = 0.4 * resolution * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    return np.stack([pts - half, pts + half], axis=1)


def draw_cells(fig, ax, cells, min_eigenvalue, weak_direction, klass, resolution, floor,
                line_collection):
    """The eigenvalue image and the weak-direction ticks on ``ax``; returns the image extent.

    ``floor`` is the smallest eigenvalue shown (log10 colour scale);
    ``line_collection`` is matplotlib's ``LineCollection`` class.
    """
    image, extent = cell_image(cells, np.log10(np.maximum(min_eigenvalue, floor)), resolution)
    shown = ax.imshow(image, origin="lower", extent=extent, cmap="magma",
                      interpolation="nearest")
    fig.colorbar(shown, ax=ax, label="log10 smallest eigenvalue of the information")
    degenerate = np.where(np.asarray(klass) == 1, weak_direction, np.nan)
    ticks = _ticks(cells, degenerate, resolution)
    if len(ticks):
        ax.add_collection(line_collection(ticks, colors="cyan", linewidths=0.8,
                                          label="weak direction (degenerate)"))
    return extent


def _hatch(ax, cells, resolution):
    """Hatch the union of the cells' squares: free space not audited."""
    import shapely
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    h = resolution / 2.0
    boxes = shapely.box(cells[:, 0] - h, cells[:, 1] - h, cells[:, 0] + h, cells[:, 1] + h)
    zone = shapely.union_all(boxes, grid_size=resolution / 1000.0)
    label = "free space not audited"
    for poly in shapely.get_parts(zone):
        rings = [poly.exterior, *poly.interiors]
        verts = np.concatenate([np.asarray(r.coords) for r in rings])
        codes = np.concatenate([[Path.MOVETO] + [Path.LINETO] * (len(r.coords) - 2)
                                + [Path.CLOSEPOLY] for r in rings])
        ax.add_patch(PathPatch(Path(verts, codes), facecolor="none", edgecolor="0.45",
                               hatch="////", linewidth=0.5, label=label))
        label = None
    ax.legend(loc="upper right", fontsize=7)


def write_heatmap(path, cells, min_eigenvalue, weak_direction, klass, resolution: float,
                  linemap=None, *, title: str = "", floor: float = 1.0,
                  unaudited=None) -> None:
    """Heatmap PNG of log10 of the smallest information eigenvalue, map on top.

    Parameters
    ----------
    path : path-like
    cells : ndarray, shape (C, 2)
    min_eigenvalue : ndarray, shape (C,)
    weak_direction : ndarray, shape (C,)
        Radians (NaN: no tick).  Ticks are drawn on degenerate cells.
    klass : ndarray of int, shape (C,)
    resolution : float
        Metres.
    linemap : LineMap, optional
        Drawn with :func:`lfcs.io.figures.maps.draw_map`.
    title : str
    floor : float
        Eigenvalues below it are shown at it (log scale).
    unaudited : ndarray, shape (U, 2), optional
        Free cells of the envelope that were not audited: hatched.
    """
    from matplotlib.collections import LineCollection

    cells = np.asarray(cells, float).reshape(-1, 2)
    fig, ax = pyplot().subplots(figsize=(10, 7), dpi=120)
    extent = None
    try:
        if len(cells):
            extent = draw_cells(fig, ax, cells, min_eigenvalue, weak_direction, klass,
                                 resolution, floor, LineCollection)
        if unaudited is not None and len(unaudited):
            _hatch(ax, unaudited, resolution)
        if linemap is not None and len(linemap):
            draw_map(ax, linemap, normals=False)
            if extent is not None:
                x0, y0, x1, y1 = linemap.extents()
                pad = 2 * resolution
                ax.set_xlim(min(x0, extent[0]) - pad, max(x1, extent[1]) + pad)
                ax.set_ylim(min(y0, extent[2]) - pad, max(y1, extent[3]) + pad)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(title)
    finally:
        save_figure(fig, path)
