import importlib.util

from conftest import ROOT, run_cli


def load_generator():
    spec = importlib.util.spec_from_file_location("maps_generate", ROOT / "maps" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_samples_are_what_the_generator_writes():
    for name, data in load_generator().outputs().items():
        path = ROOT / "maps" / name
        assert path.exists(), f"{path} missing: run python maps/generate.py"
        assert path.read_bytes() == data, f"{path} is stale: run python maps/generate.py"


def test_generator_script_writes_the_three_samples(tmp_path):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, str(ROOT / "maps" / "generate.py"), str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "office-layers.toml", "office-segments.json", "office.dxf"]
    assert (tmp_path / "office.dxf").read_bytes() == (ROOT / "maps" / "office.dxf").read_bytes()


def test_samples_are_valid():
    from lfcs.io.segments_json import read_segments_json
    from lfcs.layers import read_layer_config

    assert len(read_layer_config(ROOT / "maps" / "office-layers.toml").rules) == 6
    assert len(read_segments_json(ROOT / "maps" / "office-segments.json")) == 8
    result = run_cli("validate", ROOT / "maps" / "office.dxf")
    assert result.code == 0 and result.out.startswith("OK: "), result
