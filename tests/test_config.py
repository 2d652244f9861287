from pathlib import Path

import pytest

from lfcs.errors import ConfigError, InputError, UnknownComponentError
from lfcs.localization.config import PipelineConfig, build_components, load_config, make_log_reader
from lfcs.plugins.manager import load_registries

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def registries():
    return load_registries()


def test_the_example_config_holds_every_default(registries):
    cfg = load_config(ROOT / "maps" / "pipeline.toml")
    assert cfg.model_dump(exclude={"filters", "extractor", "matcher", "gate", "motion"}) == \
        PipelineConfig().model_dump(exclude={"filters", "extractor", "matcher", "gate", "motion"})
    for section, registry in (("extractor", registries.extractors), ("matcher", registries.matchers),
                              ("gate", registries.gates), ("motion", registries.motion_models)):
        comp = getattr(cfg, section)
        assert comp.name == getattr(PipelineConfig(), section).name
        model = registry.get(comp.name).params
        assert model.model_validate(comp.params) == model(), section
    assert [f.name for f in cfg.filters] == ["range-gate"]
    build_components(cfg, registries, source="maps/pipeline.toml")


@pytest.mark.parametrize("suffix, text", [
    (".toml", '[ekf]\nupdate = "batch"\n[[filters]]\nname = "outlier"\n'),
    (".yaml", "ekf:\n  update: batch\nfilters:\n  - name: outlier\n"),
    (".json", '{"ekf": {"update": "batch"}, "filters": [{"name": "outlier"}]}')])
def test_toml_yaml_and_json(tmp_path, suffix, text):
    path = tmp_path / f"cfg{suffix}"
    path.write_text(text)
    cfg = load_config(path)
    assert cfg.ekf.update == "batch" and cfg.filters[0].name == "outlier"


def write(tmp_path, text):
    path = tmp_path / "cfg.toml"
    path.write_text(text)
    return path


def test_unknown_key_names_the_file_and_path(tmp_path):
    path = write(tmp_path, "[ekf]\nupdat = 'batch'\n")
    with pytest.raises(InputError) as info:
        load_config(path)
    assert str(path) in str(info.value) and "ekf.updat" in str(info.value)


def test_bad_covariance(tmp_path):
    with pytest.raises(InputError, match="positive definite"):
        load_config(write(tmp_path, "[ekf]\ninitial_covariance = [0.1, -0.1, 0.1]\n"))


def test_unknown_component_lists_and_suggests(tmp_path, registries):
    path = write(tmp_path, "[extractor]\nname = 'split-and-marge'\n")
    with pytest.raises(UnknownComponentError) as info:
        build_components(load_config(path), registries, source=path)
    msg = str(info.value)
    assert str(path) in msg and "did you mean 'split-and-merge'?" in msg and "available:" in msg


def test_wrong_parameter_type_names_the_key_path(tmp_path, registries):
    path = write(tmp_path, "[matcher.params]\nprobability = 'high'\n")
    with pytest.raises(ConfigError) as info:
        build_components(load_config(path), registries, source=path)
    assert "matcher.params.probability" in str(info.value) and str(path) in str(info.value)
    path = write(tmp_path, "[[filters]]\nname = 'range-gate'\n[filters.params]\nmin_rang = 1\n")
    with pytest.raises(ConfigError, match=r"filters\[0\]\.params\.min_rang"):
        build_components(load_config(path), registries, source=path)


def test_log_reader_by_suffix_or_name(tmp_path, registries):
    cfg = PipelineConfig()
    assert make_log_reader(cfg, registries, "x/intel.clf.gz")[0] == "carmen"
    assert make_log_reader(cfg, registries, "x/intel.bag")[0] in registries.log_readers.names()
    with pytest.raises(InputError, match="no log reader for this file name"):
        make_log_reader(cfg, registries, tmp_path / "log.weird")
    named = PipelineConfig.model_validate({"log": {"reader": "jsonl"}})
    assert make_log_reader(named, registries, tmp_path / "log.weird")[0] == "jsonl"
