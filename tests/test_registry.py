import pytest
from pydantic import BaseModel, ConfigDict

from lfcs.errors import ConfigError, PluginError, UnknownComponentError
from lfcs.plugins.registry import Registry


class Params(BaseModel):
    model_config = ConfigDict(extra="forbid")
    gap: float = 0.1


def make(params):
    return ("made", params.gap)


def test_create_validates_params_and_names_key():
    reg = Registry("extractor")
    reg.register("split-and-merge", make, params=Params)
    assert reg.create("split-and-merge", {"gap": 0.5}) == ("made", 0.5)
    with pytest.raises(ConfigError, match=r"extractor\.gap.*'wide'"):
        reg.create("split-and-merge", {"gap": "wide"}, source="cfg.toml", where="extractor")
    with pytest.raises(ConfigError, match="Extra inputs"):
        reg.create("split-and-merge", {"gapp": 1})


def test_unknown_name_lists_available_and_suggests():
    reg = Registry("extractor")
    reg.register("split-and-merge", make, params=Params)
    reg.register("ransac", make)
    with pytest.raises(UnknownComponentError) as err:
        reg.get("split-merge", source="cfg.toml")
    msg = str(err.value)
    assert "cfg.toml" in msg and "ransac, split-and-merge" in msg and "did you mean 'split-and-merge'" in msg


def test_a_name_registered_twice_is_an_error_when_used():
    reg = Registry("matcher")
    reg.current_plugin = "a"
    reg.register("nn", make)
    reg.register("other", make)
    reg.current_plugin = "b"
    reg.register("nn", make)                       # recorded, not fatal
    assert reg.get("other").plugin == "a"
    with pytest.raises(PluginError, match="plugin 'b': matcher 'nn' is also registered by 'a'"):
        reg.get("nn")
    reg.register("nn", make, override=True)        # an explicit override settles it
    assert reg.get("nn").plugin == "b"
    reg.current_plugin = "a"
    with pytest.raises(PluginError, match="matcher 'other' is registered twice"):
        reg.register("other", make)                # the same plugin twice is a bug


def test_factory_failure_names_plugin():
    reg = Registry("gate")
    reg.current_plugin = "broken-plugin"

    def boom(params):
        raise RuntimeError("no GPU")

    reg.register("g", boom)
    with pytest.raises(PluginError, match="broken-plugin.*no GPU"):
        reg.create("g")


def test_for_suffix_prefers_longest():
    reg = Registry("log reader")
    reg.register("jsonl", make, suffixes=(".json",))
    reg.register("scans", make, suffixes=(".scans.txt.gz",))
    reg.register("gz", make, suffixes=(".gz",))
    assert reg.for_suffix("a/B.SCANS.TXT.GZ").name == "scans"
    assert reg.for_suffix("x.gz").name == "gz"
    assert reg.for_suffix("x.csv") is None
