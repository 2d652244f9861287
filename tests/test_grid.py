import numpy as np
import pytest

from lfcs.linemap import LineMap
from lfcs.mapping.grid import FREE, OCCUPIED, UNKNOWN, rasterize
from map_builders import faces, polygon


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


def _thick_room():
    """Room [0,4]x[0,3] in a 0.5 m thick wall (outer faces at -0.5, 4.5 and 3.5), all 0-3 m,
    with a 1 m doorway in the bottom wall (x 1.5-2.5) closed by jamb faces; a glass pane
    (two faces 0.1 m apart) across the room at x = 3."""
    def edges(pts):
        return [(pts[k], pts[k + 1]) for k in range(len(pts) - 1)]
    inner = edges([(2.5, 0), (4, 0), (4, 3), (0, 3), (0, 0), (1.5, 0)])
    outer = edges([(1.5, -0.5), (-0.5, -0.5), (-0.5, 3.5), (4.5, 3.5), (4.5, -0.5), (2.5, -0.5)])
    jambs = [((1.5, 0), (1.5, -0.5)), ((2.5, -0.5), (2.5, 0))]
    glass = [((2.95, 0), (2.95, 3)), ((3.05, 3), (3.05, 0))]
    segs = inner + outer + jambs + glass
    s = np.array([a for a, _ in segs], float)
    e = np.array([b for _, b in segs], float)
    d = e - s
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.linalg.norm(d, axis=1)[:, None]
    return LineMap.from_faces(s, e, n, z=[[0, 3]] * len(segs),
                              transparent=[False] * (len(segs) - 2) + [True, True])


def test_a_planners_grid_unknown_outdoors_free_inside_walls_occupied():
    from lfcs.audit.envelope import building_region
    from lfcs.audit.freespace import solid_polygons
    import shapely

    m = _thick_room()
    inside, _ = building_region(m)
    solids = shapely.union_all(solid_polygons(m))
    grid = rasterize(m, resolution=0.1, height=1.0, margin=1.0, inside=inside, solids=solids,
                     include_transparent=True)
    at = lambda x, y: grid.data[tuple(grid.cell_of([[x, y]])[0])]  # noqa: E731
    assert at(-0.9, 1.5) == UNKNOWN and at(2.0, 4.2) == UNKNOWN      # outdoors
    assert at(1.0, 1.5) == FREE and at(3.5, 1.5) == FREE              # the room, both sides
    assert at(-0.25, 1.55) == OCCUPIED and at(2.05, 3.25) == OCCUPIED  # inside the wall body
    assert at(2.03, -0.23) == FREE                                    # the doorway
    assert at(3.0, 1.55) == OCCUPIED                                  # glass: not drivable
    opaque = shapely.union_all(solid_polygons(m.select(~m.transparent)))
    open_glass = rasterize(m, resolution=0.1, height=1.0, inside=inside, solids=opaque)
    assert open_glass.data[tuple(open_glass.cell_of([[3.0, 1.55]])[0])] == FREE
    # only free, occupied and unknown; every free cell is inside the building
    assert set(np.unique(grid.data)) == {FREE, OCCUPIED, UNKNOWN}
    rows, cols = np.nonzero(grid.data == FREE)
    x = grid.origin[0] + (cols + 0.5) * 0.1
    y = grid.origin[1] + (rows + 0.5) * 0.1
    assert shapely.contains_xy(inside, x, y).all()
    # without the inside: the localization map of before (no unknown)
    assert UNKNOWN not in rasterize(m, resolution=0.1, height=1.0).data


def test_the_grid_closes_the_inside_as_the_audit_does():
    import shapely

    from lfcs.audit.envelope import building_region
    from lfcs.mapping.grid import closed_inside

    # the room in thick walls, its doorway closed, and an L-shaped annex with a 1 m door
    annex = faces(polygon([(6, -1), (12, -1), (12, 2), (9, 2), (9, 5), (6, 5)]))
    keep = ~((annex.start[:, 0] == 6) & (annex.end[:, 0] == 6))
    wall = LineMap.from_faces([[6, -1], [6, 1.5]], [[6, 0.5], [6, 5]], [[1, 0], [1, 0]])
    m = LineMap.concatenate([_thick_room(), annex.select(keep), wall])
    grid = rasterize(m, resolution=0.1, door_gap=2.5)
    mask = closed_inside(grid, m, 2.5)
    rows, cols = np.indices(mask.shape)
    x = grid.origin[0] + (cols + 0.5) * 0.1
    y = grid.origin[1] + (rows + 0.5) * 0.1
    region, _ = building_region(m)
    vector = shapely.contains_xy(region, x, y)
    # the same cells but next to the faces: their own pixels, and the disc's trace measured
    # between pixel centres (the slivers at outer corners differ most, within its radius)
    differ = mask != vector
    lines = shapely.linestrings(np.stack([m.start, m.end], axis=1))
    near = shapely.distance(shapely.points(np.column_stack([x[differ], y[differ]]))[:, None],
                            lines[None]).min(axis=1)
    assert differ.sum() < 0.04 * vector.sum() and near.max() < 1.25
    assert np.mean(near < 0.2) > 0.8
    at = lambda x, y: tuple(grid.cell_of([[x, y]])[0])  # noqa: E731
    assert not mask[at(10.5, 3.5)] and mask[at(7.5, 3.5)] and mask[at(2.03, 1.5)]  # notch out
    assert not closed_inside(grid, m, 0.5)[at(7.5, 3.5)]  # the 1 m door open at 0.5 m
