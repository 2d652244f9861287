"""ROS ``map_server`` occupancy maps (PGM image + YAML), as nav2 AMCL loads them.

:func:`write_ros_map` writes ``NAME.yaml`` and the binary PGM (``P5``) it
names, together and atomically (:func:`~lfcs.io.files.atomic.atomic_outputs`)::

    image: NAME.pgm
    mode: trinary
    resolution: 0.05
    origin: [x, y, 0.0]
    negate: 0
    occupied_thresh: 0.65
    free_thresh: 0.196

Pixels: occupied 0 (black), free 254, unknown 205; the image's first row is
the top of the map (highest y).  :func:`read_ros_map` reads both back.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lfcs.errors import InputError
from lfcs.io.files.atomic import atomic_outputs
from lfcs.io.files.textfile import valid_text
from lfcs.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

__all__ = ["write_ros_map", "read_ros_map", "pgm_bytes", "ros_map_yaml", "PIXEL"]

#: PGM pixel value of each cell value (trinary, negate 0).
PIXEL = {OCCUPIED: 0, FREE: 254, UNKNOWN: 205}
OCCUPIED_THRESH, FREE_THRESH = 0.65, 0.196


def pgm_bytes(grid: OccupancyGrid) -> bytes:
    """The binary PGM (P5, maxval 255) of a grid, top row first."""
    pixels = np.full(grid.data.shape, PIXEL[UNKNOWN], np.uint8)
    pixels[grid.data == OCCUPIED] = PIXEL[OCCUPIED]
    pixels[grid.data == FREE] = PIXEL[FREE]
    rows, cols = grid.data.shape
    header = f"P5\n# lfcs export-grid, resolution {grid.resolution:g} m\n{cols} {rows}\n255\n"
    return header.encode("ascii") + pixels[::-1].tobytes()


def ros_map_yaml(grid: OccupancyGrid, image: str) -> str:
    """The map_server YAML text naming ``image`` (relative to the YAML)."""
    x, y = grid.origin
    return (f"image: {image}\nmode: trinary\nresolution: {grid.resolution!r}\n"
            f"origin: [{float(x)!r}, {float(y)!r}, 0.0]\nnegate: 0\n"
            f"occupied_thresh: {OCCUPIED_THRESH}\nfree_thresh: {FREE_THRESH}\n")


def write_ros_map(grid: OccupancyGrid, yaml_path) -> Path:
    """Write ``yaml_path`` and the PGM beside it (same stem), both or neither.

    Returns
    -------
    Path
        The PGM path.
    """
    yaml_path = Path(yaml_path)
    pgm_path = yaml_path.with_suffix(".pgm")
    if valid_text(pgm_path.name) != pgm_path.name:  # bytes of the name that are not UTF-8
        raise InputError(yaml_path, "the file name is not UTF-8 text, so the map YAML cannot "
                                    "name its image; choose another output path")
    with atomic_outputs(pgm_path, yaml_path) as (pgm_tmp, yaml_tmp):
        pgm_tmp.write_bytes(pgm_bytes(grid))
        yaml_tmp.write_text(ros_map_yaml(grid, pgm_path.name), encoding="utf-8")
    return pgm_path


def _parse_pgm(path: Path, data: bytes) -> np.ndarray:
    tokens, pos = [], 0
    while len(tokens) < 4:
        while pos < len(data) and data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while end < len(data) and not data[end:end + 1].isspace():
            end += 1
        tokens.append(data[pos:end])
        pos = end
    if tokens[0] != b"P5" or tokens[3] != b"255":
        raise InputError(path, "not a binary 8-bit PGM (P5, maxval 255)")
    cols, rows = int(tokens[1]), int(tokens[2])
    pixels = np.frombuffer(data[pos + 1:pos + 1 + rows * cols], np.uint8)
    if pixels.size != rows * cols:
        raise InputError(path, f"PGM truncated: {pixels.size} of {rows * cols} pixels")
    return pixels.reshape(rows, cols)


def read_ros_map(yaml_path) -> tuple[OccupancyGrid, dict]:
    """Read a map_server YAML and its image (trinary, negate 0, PGM only).

    Returns
    -------
    grid : OccupancyGrid
    meta : dict
        The YAML's keys.
    """
    from lfcs.io.files.jsonfile import load_structured

    yaml_path = Path(yaml_path)
    meta = load_structured(yaml_path)
    if not isinstance(meta, dict) or "image" not in meta:
        raise InputError(yaml_path, "not a map_server YAML (no 'image')")
    image = yaml_path.parent / meta["image"]
    try:
        pixels = _parse_pgm(image, image.read_bytes())[::-1]
    except (OSError, ValueError, IndexError) as exc:
        raise InputError(image, f"cannot read PGM: {exc}") from None
    p = (255 - pixels.astype(float)) / 255.0
    data = np.full(pixels.shape, UNKNOWN, np.int8)
    data[p > float(meta.get("occupied_thresh", OCCUPIED_THRESH))] = OCCUPIED
    data[p < float(meta.get("free_thresh", FREE_THRESH))] = FREE
    origin = meta.get("origin", [0.0, 0.0, 0.0])
    return OccupancyGrid(data, float(meta["resolution"]), (float(origin[0]),
                                                             float(origin[1]))), meta
