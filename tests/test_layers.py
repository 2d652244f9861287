"""Layer config files and layer selection."""

from __future__ import annotations

import json
import math
import string

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.errors import InputError
from lfcs.mapping.layers import LayerConfig, LayerSettings, matches_any, read_layer_config

EXAMPLE = """
[defaults]
sigma = 0.03

[[layer]]
pattern = "wall*"
z = [0.0, 3.0]

[[layer]]
pattern = "Wall glass"
transparent = true

[[layer]]
pattern = "glass*"
z = [0.0, 2.5]
transparent = true
sigma = 0.01

[[layer]]
pattern = "text*"
include = false
"""


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_toml_rules_first_match_wins_and_defaults_fill_in(tmp_path):
    config = read_layer_config(write(tmp_path, "layers.toml", EXAMPLE))
    assert config.settings("WALL HIGH") == LayerSettings(True, (0.0, 3.0), False, 0.03, 0)
    # "wall*" comes first, so the "Wall glass" rule never applies
    assert config.settings("wall glass").transparent is False
    assert config.settings("glass-1") == LayerSettings(True, (0.0, 2.5), True, 0.01, 2)
    assert config.settings("Texts").include is False
    assert config.settings("furniture") == LayerSettings(True, None, False, 0.03, None)


def test_rules_include_when_defaults_exclude(tmp_path):
    config = read_layer_config(write(tmp_path, "l.toml", '[defaults]\ninclude = false\n'
                                     '[[layer]]\npattern = "wall*"\nz = [0.0, 3.0]\n'))
    assert config.settings("wall high").include is True
    assert config.settings("furniture").include is False


def test_resolve_lists_each_layer_once(tmp_path):
    config = read_layer_config(write(tmp_path, "layers.toml", EXAMPLE))
    resolved = config.resolve(["a", "wall", "a"])
    assert list(resolved) == ["a", "wall"] and resolved["wall"].rule == 0


def test_yaml_and_json_configs(tmp_path):
    data = {"layer": [{"pattern": "desk*", "z": [0, 0.75]}], "defaults": {"include": False}}
    from_json = read_layer_config(write(tmp_path, "l.json", json.dumps(data)))
    from_yaml = read_layer_config(write(tmp_path, "l.yaml",
                                        "defaults: {include: false}\nlayer:\n"
                                        "  - {pattern: 'desk*', z: [0, 0.75]}\n"))
    assert from_json == from_yaml
    assert from_json.settings("Desk 1").z == (0.0, 0.75)
    assert from_json.settings("walls").include is False


def test_infinite_heights_allowed(tmp_path):
    config = read_layer_config(write(tmp_path, "l.toml",
                                     '[[layer]]\npattern = "*"\nz = [-inf, inf]\n'))
    assert config.settings("x").z == (-math.inf, math.inf)


@pytest.mark.parametrize("text, needles", [
    ('[[layer]]\npattern = "a"\ncolour = "red"\n', ["layer[0].colour", "Extra inputs"]),
    ('[[layer]]\npattern = "a"\nz = [3.0, 0.0]\n', ["layer[0].z", "above z_max"]),
    ('[[layer]]\npattern = "a"\nz = [nan, 1.0]\n', ["layer[0].z", "NaN"]),
    ('[[layer]]\npattern = "a"\nsigma = -0.1\n', ["layer[0].sigma", "greater than 0"]),
    ('[defaults]\nsigma = inf\n', ["defaults.sigma"]),
    ('[[layer]]\nz = [0.0, 1.0]\n', ["layer[0].pattern", "required"]),
    ('[[layer]]\npattern = ""\n', ["layer[0].pattern"]),
    ('[[layer]\npattern = "a"\n', ["invalid TOML"]),
    ('unknown = 1\n', ["unknown", "Extra inputs"]),
])
def test_bad_configs_name_the_key(tmp_path, text, needles):
    path = write(tmp_path, "bad.toml", text)
    with pytest.raises(InputError) as err:
        read_layer_config(path)
    assert err.value.path == str(path)
    for needle in needles:
        assert needle in err.value.problem, err.value.problem


def test_missing_and_empty_config(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        read_layer_config(tmp_path / "none.toml")
    with pytest.raises(InputError, match="empty"):
        read_layer_config(write(tmp_path, "e.toml", ""))


def test_matches_any():
    assert matches_any("Wall High", ["wall*"])
    assert matches_any("anything", None)
    assert not matches_any("doors", ["wall*", "col?mns"])
    assert matches_any("Columns", ["wall*", "col?mns"])
    assert not matches_any("x", [])


@given(st.text(alphabet=string.ascii_letters + string.digits + " _-.*?[]", min_size=1,
               max_size=12))
def test_star_matches_all_and_escaped_name_matches_itself_any_case(name):
    config = LayerConfig.model_validate({"layer": [{"pattern": "*", "include": False}]})
    assert config.settings(name).include is False
    literal = "".join(f"[{c}]" if c in "*?[" else c for c in name)
    assert matches_any(name, [literal]) and matches_any(name.swapcase(), [literal])
    assert not matches_any(name + "x", [literal])


@settings(max_examples=60, deadline=None)
@given(st.lists(st.text(min_size=1, max_size=12), min_size=1, max_size=6,
                unique_by=lambda s: s.lower()))
def test_a_written_config_reads_back_each_layer_under_its_own_rule(names):
    """format_layer_config + glob_escape: any layer names (quotes, globs, newlines)."""
    import tempfile
    from pathlib import Path

    from lfcs.mapping.layers import format_layer_config, glob_escape, read_layer_config

    rules = [({"pattern": glob_escape(n), "role": "walls", "z": [0.0, 3.0]}, f"{n}: walls")
             for n in names]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "layers.toml"
        path.write_text(format_layer_config(rules, header="a\nheader"), encoding="utf-8")
        config = read_layer_config(path)
    assert [config.settings(n).rule for n in names] == list(range(len(names)))
    assert all(config.settings(n).role == "walls" for n in names)
