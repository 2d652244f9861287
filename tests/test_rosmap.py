import numpy as np
import pytest
import yaml

from lfcs.io.maps.rosmap import pgm_bytes, read_ros_map, write_ros_map
from lfcs.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid


def small_grid():
    data = np.full((3, 4), FREE, np.int8)
    data[0, 0] = OCCUPIED   # bottom-left
    data[2, 3] = UNKNOWN    # top-right
    return OccupancyGrid(data, 0.05, (-1.5, 2.25))


def test_pgm_layout_top_row_first():
    raw = pgm_bytes(small_grid())
    header, pixels = raw[: raw.index(b"255\n") + 4], raw[raw.index(b"255\n") + 4:]
    assert header.startswith(b"P5\n") and b"\n4 3\n" in header
    img = np.frombuffer(pixels, np.uint8).reshape(3, 4)
    assert img[2, 0] == 0 and img[0, 3] == 205 and img[1, 1] == 254


def test_yaml_is_nav2_compatible_and_round_trips(tmp_path):
    path = tmp_path / "map.yaml"
    pgm = write_ros_map(small_grid(), path)
    assert pgm == tmp_path / "map.pgm" and pgm.exists()
    meta = yaml.safe_load(path.read_text())
    assert meta == {"image": "map.pgm", "mode": "trinary", "resolution": 0.05,
                    "origin": [-1.5, 2.25, 0.0], "negate": 0, "occupied_thresh": 0.65,
                    "free_thresh": 0.196}
    back, _ = read_ros_map(path)
    assert np.array_equal(back.data, small_grid().data) and back.origin == (-1.5, 2.25)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map.pgm", "map.yaml"]


def test_failed_write_leaves_nothing(tmp_path, monkeypatch):
    import lfcs.io.maps.rosmap as rosmap

    def boom(grid, image):
        raise RuntimeError("disk full")

    monkeypatch.setattr(rosmap, "ros_map_yaml", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        write_ros_map(small_grid(), tmp_path / "map.yaml")
    assert list(tmp_path.iterdir()) == []
