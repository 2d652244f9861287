import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from lfcs.io.figures.maps import draw_map, height_values, layer_colors
from lfcs.linemap import LineMap


def sample_map():
    return LineMap.from_faces(
        start=[[0, 0], [4, 0], [4, 3]], end=[[4, 0], [4, 3], [0, 3]],
        normal=[[0, 1], [-1, 0], [0, -1]],
        z=[[0, 3], [0, 0.75], [-np.inf, np.inf]], layer=["walls", "furniture", "walls"],
        transparent=[False, False, True])


@pytest.fixture
def ax():
    fig, axes = plt.subplots()
    yield axes
    plt.close(fig)


def test_draw_map_by_layer_draws_every_face(ax):
    art = draw_map(ax, sample_map())
    opaque = art.segments.get_segments()
    assert len(opaque) == 2 and np.allclose(opaque[0], [[0, 0], [4, 0]])
    assert len(art.glass.get_segments()) == 1
    assert art.glass.get_linestyle()[0][1] is not None  # dashed
    names = [n for n, _ in art.legend]
    assert names == ["furniture", "walls"]
    colors = art.segments.get_colors()
    assert not np.allclose(colors[0], colors[1])  # walls vs furniture differ
    assert ax.get_xlim()[0] < 0 < 4 < ax.get_xlim()[1]


def test_normal_ticks_point_to_free_space(ax):
    art = draw_map(ax, sample_map(), normal_scale=0.25)
    uv = np.column_stack([art.normals.U, art.normals.V])
    assert np.allclose(uv / np.linalg.norm(uv, axis=1)[:, None], sample_map().normal)
    offsets = art.normals.get_offsets()
    assert np.allclose(offsets[0], [2, 0])


def test_no_normals_and_color_by_height(ax):
    art = draw_map(ax, sample_map(), color_by="height", normals=False)
    assert art.normals is None and art.mappable is not None
    assert art.legend == []
    assert np.allclose(height_values(sample_map().z), [3, 0.75, 3])
    lo, hi = art.mappable.get_clim()
    assert (lo, hi) == (0.75, 3.0)


def test_layer_colors_same_layer_same_colour():
    colors, legend = layer_colors(["a", "b", "a"])
    assert np.allclose(colors[0], colors[2]) and not np.allclose(colors[0], colors[1])
    assert [n for n, _ in legend] == ["a", "b"]


def test_empty_map_and_bad_color_by(ax, tmp_path):
    art = draw_map(ax, LineMap.empty())
    assert len(art.segments.get_segments()) == 0 and art.normals is None
    with pytest.raises(ValueError, match="color_by"):
        draw_map(ax, sample_map(), color_by="colour")
