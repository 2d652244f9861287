"""Issue 20's known answers on the generated L-shaped sample (``maps/l-office.dxf``,
written by ``maps/generate.py`` with its answers as constants): the map of its layer
config, the audit of its inside, its rooms and the nav2 grid."""

import json

import numpy as np
import pytest
from conftest import ROOT, run_cli
from shapely.geometry import Point, Polygon
from test_maps_generate import load_generator

GEN = load_generator()
L = Polygon(GEN.L_OUTLINE)
INDOOR_M2 = sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in GEN.L_ROOMS.values())


@pytest.fixture(scope="module")
def office(tmp_path_factory):
    d = tmp_path_factory.mktemp("lo")
    res = run_cli("convert", ROOT / "maps/l-office.dxf", "--layer-config",
                  ROOT / "maps/l-office-layers.toml", "-o", d / "m.json", "-q")
    assert res.code == 0, res
    return d


def _audit(d, name, *extra):
    res = run_cli("audit", d / "m.json", "--height", "2.0", "--json", d / name, "-q", *extra)
    assert res.code == 0, res
    return json.loads((d / name).read_text())


def test_the_audit_covers_the_inside_and_nothing_outdoors(office):
    full = _audit(office, "a0.json", "--clearance", "0")
    s = full["summary"]
    assert s["audited_area_m2"] == pytest.approx(INDOOR_M2, rel=0.05)
    assert s["outdoor_area_m2"] > 0.5 * (L.convex_hull.area - L.area)  # the L's notch
    xy = np.column_stack([full["per_cell"]["x"], full["per_cell"]["y"]])
    outdoors = sum(not L.contains(Point(p)) for p in xy)
    assert outdoors <= 0.01 * len(xy)
    names = {r["name"] for r in full["rooms"]}
    # every room named, the open plan too (its label is centred on a desk)
    assert names == set(GEN.L_ROOMS)
    # the default keeps a robot's clearance (0.25 m) from every face: less, never more
    default = _audit(office, "a.json")["summary"]["audited_area_m2"]
    assert 0.8 * INDOOR_M2 < default < s["audited_area_m2"]


def _pgm(path):
    data = path.read_bytes()
    tokens = [t for line in data.split(b"\n")[:5] if not line.startswith(b"#")
              for t in line.split()][:4]  # P5, width, height, maxval
    assert tokens[0] == b"P5"
    w, h = int(tokens[1]), int(tokens[2])
    return np.frombuffer(data[-w * h:], np.uint8).reshape(h, w)


def test_the_grid_is_unknown_outdoors_and_free_in_doorways_and_swings(office):
    res = run_cli("export-grid", office / "m.json", "--height", "2.0", "--resolution", "0.05",
                  "-o", office / "g.yaml", "-q")
    assert res.code == 0, res
    meta = (office / "g.yaml").read_text()
    origin = [float(v) for v in meta.split("origin:")[1].split("[")[1].split("]")[0].split(",")[:2]]
    img = _pgm(office / "g.pgm")

    def at(x, y):
        col = int((x - origin[0]) / 0.05)
        row = img.shape[0] - 1 - int((y - origin[1]) / 0.05)
        return int(img[row, col])

    assert at(25.0, 15.0) == 205                      # the L's notch: outdoors, unknown
    for hinge, end, _, _ in GEN.L_DOORS:
        mid = (np.asarray(hinge) + np.asarray(end)) / 2
        assert at(*mid) == 254, (hinge, end)          # every doorway free
    assert at(5.45, 0.75) == 254                      # inside the entrance door's swing
