import json

import numpy as np
import pytest

from lfcs.errors import InputError
from lfcs.io.plans.segments_json import UNIT_SCALE, read_segments_json
from lfcs.mapping.plan import PlanReadOptions
from lfcs.plugins.manager import load_registries


def write(tmp_path, doc, name="plan.json"):
    p = tmp_path / name
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return p


def test_minimal_segment_gets_defaults(tmp_path):
    plan = read_segments_json(write(tmp_path, {"segments": [{"start": [0, 0], "end": [3, 0]}]}))
    assert plan.segments.tolist() == [[[0, 0], [3, 0]]]
    assert plan.faces.tolist() == ["both"] and plan.layer.tolist() == ["0"]
    assert plan.z.tolist() == [[-np.inf, np.inf]] and not plan.transparent[0]
    assert plan.units == "m" and plan.units_source == "default" and plan.sigma[0] == 0.02
    assert plan.counts["read"] == {"segment": 1}


@pytest.mark.parametrize("unit", sorted(UNIT_SCALE))
def test_units_scale_coordinates_heights_and_seeds(tmp_path, unit):
    doc = {"units": unit, "seeds": [[10, 20]],
           "segments": [{"start": [0, 0], "end": [100, 0], "z": [0, 300], "faces": "left",
                         "layer": "walls", "transparent": True}]}
    plan = read_segments_json(write(tmp_path, doc))
    s = UNIT_SCALE[unit]
    assert np.allclose(plan.segments[0], [[0, 0], [100 * s, 0]])
    assert np.allclose(plan.z[0], [0, 300 * s]) and np.allclose(plan.seeds, [[10 * s, 20 * s]])
    assert plan.units == unit and plan.units_source == "file" and plan.scale == s
    assert plan.faces[0] == "left" and plan.transparent[0] and plan.layer[0] == "walls"


def test_units_override_and_open_height(tmp_path):
    doc = {"units": "m", "segments": [{"start": [0, 0], "end": [1000, 0], "z": [None, 2000]}]}
    plan = read_segments_json(write(tmp_path, doc), PlanReadOptions(units="mm"))
    assert np.allclose(plan.segments[0, 1], [1, 0]) and plan.units_source == "--units"
    assert plan.z[0, 0] == -np.inf and plan.z[0, 1] == 2.0


def test_layer_globs_select_and_count_skipped(tmp_path):
    doc = {"segments": [{"start": [0, 0], "end": [1, 0], "layer": "wall-a"},
                        {"start": [0, 1], "end": [1, 1], "layer": "desk"}]}
    p = write(tmp_path, doc)
    plan = read_segments_json(p, PlanReadOptions(layers=["wall*"]))
    assert plan.layer.tolist() == ["wall-a"] and plan.counts["excluded"] == {"segment": 1}
    with pytest.raises(InputError, match=r"available layers: desk, wall-a"):
        read_segments_json(p, PlanReadOptions(layers=["glass"]))


@pytest.mark.parametrize("doc, needles", [
    ({"segments": [{"start": [0, 0]}]}, ["segments[0].end", "Field required"]),
    ({"segments": [{"start": [0, "a"], "end": [1, 1]}]}, ["segments[0].start[1]", "'a'"]),
    ({"segments": [{"start": [0, 0], "end": [1, 1], "faces": "up"}]}, ["segments[0].faces", "'up'"]),
    ({"segments": [{"start": [0, 0], "end": [1, 1], "colour": 1}]}, ["segments[0].colour"]),
    ({"segments": [{"start": [0, 0], "end": [1, 1], "z": [3, 1]}]}, ["z_min 3"]),
    ({"units": "furlong", "segments": [{"start": [0, 0], "end": [1, 1]}]}, ["units", "furlong"]),
    ({"segments": []}, ["segments"]),
    ({"segments": [{"start": [0, "1"], "end": [1, 1]}]}, ["segments[0].start[1]", "'1'"]),
    ({"segments": [{"start": [0, True], "end": [1, 1]}]}, ["segments[0].start[1]", "True"]),
    ({"segments": [{"start": [0, 0], "end": [1, 1], "transparent": 1}]}, ["transparent"]),
    ([1, 2], ["expected a JSON object"]),
    ('{"segments": [{"start": [0, 1e999], "end": [1, 1]}]}', ["segments[0].start[1]", "inf"]),
])
def test_bad_documents_name_path_and_value(tmp_path, doc, needles):
    p = write(tmp_path, doc)
    with pytest.raises(InputError) as err:
        read_segments_json(p)
    for needle in [str(p), *needles]:
        assert needle in str(err.value)


@pytest.mark.parametrize("text, needle", [
    ('{"segments": [{"start": [NaN, 0], "end": [1, 1]}]}', "NaN"),
    ('{"segments": [{"start": [Infinity, 0], "end": [1, 1]}]}', "Infinity"),
    ('{"segments": [{"start": [0, 0], "end"', "invalid JSON"),
    ("", "empty"),
])
def test_non_json_and_constants(tmp_path, text, needle):
    with pytest.raises(InputError, match=needle):
        read_segments_json(write(tmp_path, text))


def test_binary_file(tmp_path):
    p = tmp_path / "garbage.json"
    p.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(InputError, match="binary"):
        read_segments_json(p)


def test_registered_as_plugin_reader(tmp_path):
    regs = load_registries()
    spec = regs.plan_readers.for_suffix("x.json")
    assert spec.name == "segments-json"
    reader = regs.plan_readers.create("segments-json")
    plan = reader.read(write(tmp_path, {"segments": [{"start": [0, 0], "end": [1, 0]}]}),
                       PlanReadOptions())
    assert len(plan) == 1


def test_layer_config_sets_heights_glass_sigma_and_exclusions(tmp_path):
    from lfcs.mapping.layers import LayerConfig

    config = LayerConfig.model_validate({"layer": [
        {"pattern": "wall*", "z": [0, 3], "sigma": 0.05},
        {"pattern": "glass", "transparent": True},
        {"pattern": "text", "include": False}]})
    doc = {"segments": [{"start": [0, 0], "end": [1, 0], "layer": "Walls"},
                        {"start": [0, 1], "end": [1, 1], "layer": "walls", "z": [0, 1]},
                        {"start": [0, 2], "end": [1, 2], "layer": "glass"},
                        {"start": [0, 3], "end": [1, 3], "layer": "text"}]}
    plan = read_segments_json(write(tmp_path, doc), PlanReadOptions(layer_config=config))
    assert plan.layer.tolist() == ["Walls", "walls", "glass"]
    assert plan.z.tolist() == [[0, 3], [0, 1], [-np.inf, np.inf]]
    assert plan.transparent.tolist() == [False, False, True]
    assert plan.sigma.tolist() == [0.05, 0.05, 0.02]
