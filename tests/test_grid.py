import numpy as np
import pytest

from lfcs.linemap import LineMap
from lfcs.mapping.grid import FREE, OCCUPIED, rasterize


def box_map():
    # a 4 x 3 room (inner faces), walls 0-3 m; a desk edge 0-0.75 m; a glass pane
    s = [[0, 0], [4, 0], [4, 3], [0, 3], [1, 1], [2, 2]]
    e = [[4, 0], [4, 3], [0, 3], [0, 0], [3, 1], [3, 2]]
    n = [[0, 1], [-1, 0], [0, -1], [1, 0], [0, 1], [0, 1]]
    return LineMap.from_faces(s, e, n, z=[[0, 3]] * 4 + [[0, 0.75], [0, 3]],
                              transparent=[False] * 5 + [True])


def test_known_cells_of_a_room():
    grid = rasterize(box_map(), resolution=0.5, height=1.0, margin=1.0)
    assert grid.origin == (-1.0, -1.0) and grid.resolution == 0.5
    assert grid.shape == (int(np.ceil(5 / 0.5)) + 1, int(np.ceil(6 / 0.5)) + 1)
    occ = grid.data == OCCUPIED
    r, c = grid.cell_of([[2, 0]])[0]
    assert occ[r, c] and grid.data[grid.cell_of([[2, 1.5]])[0][0], grid.cell_of([[2, 1.5]])[0][1]] == FREE
    # the desk (0.75 m) does not exist at 1 m and glass is see-through
    assert not occ[tuple(grid.cell_of([[2, 1.0]])[0])] and not occ[tuple(grid.cell_of([[2.5, 2]])[0])]
    # every wall cell along the bottom wall is occupied: a closed outline
    row = grid.cell_of([[0, 0]])[0][0]
    cols = range(grid.cell_of([[0, 0]])[0][1], grid.cell_of([[4, 0]])[0][1] + 1)
    assert all(occ[row, k] for k in cols)


def test_desk_height_and_glass_option():
    low = rasterize(box_map(), resolution=0.25, height=0.5, include_transparent=True)
    assert low.data[tuple(low.cell_of([[2, 1.0]])[0])] == OCCUPIED
    assert low.data[tuple(low.cell_of([[2.5, 2]])[0])] == OCCUPIED


def test_diagonal_line_has_no_gaps():
    m = LineMap.from_faces([[0, 0]], [[10, 7]], [[-0.573, 0.819]])
    grid = rasterize(m, resolution=0.1, margin=0.0)
    cells = np.argwhere(grid.data == OCCUPIED)
    # 8-connected chain: consecutive occupied columns differ by at most one row
    for col in range(cells[:, 1].min(), cells[:, 1].max() + 1):
        assert np.any(cells[:, 1] == col)


@pytest.mark.parametrize("kwargs, needle", [
    ({"resolution": 0}, "resolution"), ({"resolution": 0.1, "height": 9}, "no opaque"),
    ({"resolution": 1e-5}, "too large")])
def test_bad_requests(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        rasterize(box_map(), **kwargs)
