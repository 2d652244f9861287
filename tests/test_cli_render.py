import pytest
from conftest import ROOT, assert_user_error, run_cli

SEGMENTS = ROOT / "maps" / "office-segments.json"


@pytest.fixture(scope="module")
def map_file(tmp_path_factory):
    from lfcs.io.maps.mapjson import write_map
    from lfcs.io.plans.segments_json import read_segments_json
    from lfcs.mapping.convert import plan_to_linemap
    from lfcs.mapping.plan import PlanReadOptions

    out = tmp_path_factory.mktemp("render") / "map.json"
    plan = read_segments_json(SEGMENTS, PlanReadOptions(layers=["walls", "furniture"]))
    write_map(plan_to_linemap(plan)[0], out)
    return out


def test_png_and_svg(map_file, tmp_path):
    png, svg = tmp_path / "m.png", tmp_path / "m.svg"
    assert run_cli("render", map_file, "-o", png).code == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    result = run_cli("render", map_file, "-o", svg, "--color-by", "height", "--height", "0.5")
    assert result.code == 0, result
    assert result.out.strip().startswith(f"wrote {svg} (") and "at 0.5 m)" in result.out
    text = svg.read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text and "at 0.5 m" in text


def test_svg_is_reproducible(map_file, tmp_path):
    from lfcs.io.figures.maps import write_map_picture
    from lfcs.io.maps.mapjson import read_map

    a, b = tmp_path / "a.svg", tmp_path / "b.svg"
    for out in (a, b):
        write_map_picture(read_map(map_file), out, "svg", "layer", True, 100, map_file, None)
    assert a.read_bytes() == b.read_bytes()


@pytest.mark.parametrize("args, needles", [
    (["-o", "{tmp}/m.gif"], ["unknown picture format '.gif'"]),
    (["-o", "{tmp}/m.png", "--height", "5"], ["no map line exists at height 5 m"]),
])
def test_bad_requests_leave_no_picture(map_file, tmp_path, args, needles):
    args = [a.format(tmp=tmp_path) for a in args]
    assert_user_error(run_cli("render", map_file, *args), *needles)
    assert list(tmp_path.iterdir()) == []


def test_not_a_map(tmp_path):
    out = tmp_path / "m.png"
    assert_user_error(run_cli("render", SEGMENTS, "-o", out), str(SEGMENTS), "schema")
    assert not out.exists()
