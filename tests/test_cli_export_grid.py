import pytest
import yaml
from conftest import ROOT, assert_user_error, run_cli

from lfcs.io.maps.rosmap import read_ros_map
from lfcs.mapping.grid import OCCUPIED


@pytest.fixture(scope="module")
def office_map(tmp_path_factory):
    from lfcs.io.plans.dxf_reader import read_dxf_plan
    from lfcs.io.maps.mapjson import write_map
    from lfcs.mapping.convert import plan_to_linemap
    from lfcs.mapping.layers import read_layer_config
    from lfcs.mapping.plan import PlanReadOptions

    out = tmp_path_factory.mktemp("grid") / "map.json"
    config = read_layer_config(ROOT / "maps" / "office-layers.toml")
    plan = read_dxf_plan(ROOT / "maps" / "office.dxf", PlanReadOptions(layer_config=config))
    write_map(plan_to_linemap(plan)[0], out)
    return out


def test_export_office_grid(office_map, tmp_path):
    out = tmp_path / "office.yaml"
    result = run_cli("export-grid", office_map, "--height", "1.0", "--resolution", "0.05",
                     "-o", out)
    assert result.code == 0, result
    meta = yaml.safe_load(out.read_text())
    assert meta["image"] == "office.pgm" and meta["mode"] == "trinary"
    assert meta["resolution"] == 0.05 and meta["negate"] == 0 and len(meta["origin"]) == 3
    grid, _ = read_ros_map(out)
    # the outer wall at x = 0 is occupied; the corridor centre is free; no desk at 1 m
    assert grid.data[tuple(grid.cell_of([[0.0, 6.0]])[0])] == OCCUPIED
    assert grid.data[tuple(grid.cell_of([[8.0, 6.0]])[0])] != OCCUPIED
    assert grid.data[tuple(grid.cell_of([[2.8, 2.0]])[0])] != OCCUPIED
    low = tmp_path / "low.yaml"
    assert run_cli("export-grid", office_map, "--height", "0.5", "--resolution", "0.05",
                   "-o", low, "-q").code == 0
    low_grid, _ = read_ros_map(low)
    assert low_grid.data[tuple(low_grid.cell_of([[2.8, 2.0]])[0])] == OCCUPIED  # desk edge


@pytest.mark.parametrize("args, needles", [
    (["--height", "1", "--resolution", "0", "-o", "{tmp}/g.yaml"], ["--resolution"]),
    (["--height", "9", "--resolution", "0.1", "-o", "{tmp}/g.yaml"], ["at height 9 m"]),
    (["--height", "1", "--resolution", "1e-6", "-o", "{tmp}/g.yaml"], ["too large"]),
])
def test_bad_requests_write_nothing(office_map, tmp_path, args, needles):
    args = [a.format(tmp=tmp_path) for a in args]
    assert_user_error(run_cli("export-grid", office_map, *args), *needles)
    assert list(tmp_path.iterdir()) == []


def _room_in_thick_walls(path):
    """Room [0,4]x[0,3] in 0.5 m thick walls (closed body) with a 1 m doorway at x 1.5-2.5
    in the bottom wall, a glass pane across the room at x = 3, everything 0-3 m."""
    import numpy as np

    from lfcs.io.maps.mapjson import write_map
    from lfcs.linemap import LineMap

    def chain(points):
        return [(points[k], points[k + 1]) for k in range(len(points) - 1)]

    segs = (chain([(2.5, 0), (4, 0), (4, 3), (0, 3), (0, 0), (1.5, 0)])
            + chain([(1.5, -0.5), (-0.5, -0.5), (-0.5, 3.5), (4.5, 3.5), (4.5, -0.5), (2.5, -0.5)])
            + [((1.5, 0), (1.5, -0.5)), ((2.5, -0.5), (2.5, 0)),
               ((2.95, 0), (2.95, 3)), ((3.05, 3), (3.05, 0))])
    s, e = (np.array([p[k] for p in segs], float) for k in (0, 1))
    d = e - s
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.linalg.norm(d, axis=1)[:, None]
    write_map(LineMap.from_faces(s, e, n, z=[[0, 3]] * len(segs),
                                 transparent=[False] * (len(segs) - 2) + [True, True]), path)
    return path


def _pixel(yaml_path, x, y):
    """The PGM value (0 occupied, 205 unknown, 254 free) of the cell holding (x, y)."""
    from lfcs.io.maps.rosmap import PIXEL

    grid, _ = read_ros_map(yaml_path)
    return PIXEL[int(grid.data[tuple(grid.cell_of([[x, y]])[0])])]


def test_a_grid_nav2_plans_on(tmp_path):
    m = _room_in_thick_walls(tmp_path / "room.json")
    out = tmp_path / "g.yaml"
    res = run_cli("export-grid", m, "--height", "1", "--resolution", "0.1", "-o", out)
    assert res.code == 0, res
    assert "outside: unknown; glass occupied" in res.err
    values = {(x, y): _pixel(out, x, y) for x, y in
              [(-0.93, 1.53), (2.03, 4.23), (1.03, 1.53), (3.53, 1.53), (-0.27, 1.53),
               (2.03, 3.27), (2.03, -0.23), (3.01, 1.53)]}
    assert values == {(-0.93, 1.53): 205, (2.03, 4.23): 205,   # outdoors: unknown
                      (1.03, 1.53): 254, (3.53, 1.53): 254,    # the room, both sides of the glass
                      (-0.27, 1.53): 0, (2.03, 3.27): 0,       # inside the thick walls
                      (2.03, -0.23): 254,                      # the doorway
                      (3.01, 1.53): 0}                         # the glass pane
    free_glass = tmp_path / "f.yaml"
    assert run_cli("export-grid", m, "--height", "1", "--resolution", "0.1", "--glass", "free",
                   "-o", free_glass, "-q").code == 0
    assert _pixel(free_glass, 3.01, 1.53) == 254
    old = tmp_path / "o.yaml"
    assert run_cli("export-grid", m, "--height", "1", "--resolution", "0.1", "--outside", "free",
                   "-o", old, "-q").code == 0
    assert _pixel(old, -0.93, 1.53) == 254 and _pixel(old, -0.27, 1.53) == 254
