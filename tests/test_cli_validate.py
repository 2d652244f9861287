import pytest
from conftest import ROOT, assert_user_error, run_cli

MAPS = ROOT / "maps"


def test_ok_lines(tmp_path):
    from lfcs.io.maps.mapjson import write_map
    from lfcs.io.plans.segments_json import read_segments_json
    from lfcs.mapping.convert import plan_to_linemap

    out = tmp_path / "map.json"
    write_map(plan_to_linemap(read_segments_json(MAPS / "office-segments.json"))[0], out)
    cases = {out: "lfcs map, 11 lines", MAPS / "office-segments.json": "segments plan, 8 segments",
             MAPS / "office-layers.toml": "layer config, 6 rule(s)",
             MAPS / "office.dxf": "plan, "}
    for path, needle in cases.items():
        result = run_cli("validate", path)
        assert result.code == 0, result
        lines = result.out.splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"OK: {path}: ") and needle in lines[0]


@pytest.mark.parametrize("name, text, needles", [
    ("bad.json", '{"segments": [{"start": [0, 0], "end": [1, true]}]}', ["segments[0].end[1]"]),
    ("bad.json", '{"lines": [{"start": [0, 0]}]}', ["lines[0].end"]),
    ("bad.json", '{"colour": 1}', ["not an lfcs file"]),
    ("bad.toml", '[[layer]]\npattern = "w"\nz = [3, 1]\n', ["z_min 3"]),
    ("bad.toml", "[[layer]\n", ["invalid TOML"]),
    ("bad.json", "", ["empty"]),
])
def test_errors_are_one_line(tmp_path, name, text, needles):
    path = tmp_path / name
    path.write_text(text)
    assert_user_error(run_cli("validate", path), str(path), *needles)


def test_missing_file(tmp_path):
    assert_user_error(run_cli("validate", tmp_path / "nope.json"), "no such file")


def test_a_pipeline_config_is_checked_as_lfcs_run_reads_it(tmp_path):
    ok = run_cli("validate", MAPS / "pipeline.toml")
    assert ok.code == 0 and ok.out.startswith(f"OK: {MAPS / 'pipeline.toml'}: pipeline config: "
                                              "extractor split-and-merge, matcher jcbb"), ok
    json_cfg = tmp_path / "cfg.json"
    json_cfg.write_text('{"recovery": {"reach_factor": 1.5}}')
    assert "pipeline config" in run_cli("validate", json_cfg).out
    for text, needle in (("[recovery]\nreach_factor = -1\n", "recovery.reach_factor"),
                         ("[recovery]\nreach_factor = nan\n", "finite number"),
                         ('[extractor]\nname = "nope"\n', "unknown extractor 'nope'"),
                         ("[monitor]\nbogus = 1\n", "monitor.bogus")):
        bad = tmp_path / "bad.toml"
        bad.write_text(text)
        assert_user_error(run_cli("validate", bad), str(bad), needle)
