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
