"""The Foxglove layout shipped for recordings and the live view (docs/foxglove/lfcs-layout.json):
valid JSON, every panel of the layout configured, every topic one that lfcs records."""

import json
import re

from conftest import ROOT

from lfcs.io.recording.mcap_writer import STATS_SCHEMA, TOPICS

LAYOUT = ROOT / "docs" / "foxglove" / "lfcs-layout.json"


def _panels(node):
    if isinstance(node, str):
        return [node]
    return _panels(node["first"]) + _panels(node["second"])


def test_every_panel_of_the_layout_is_configured():
    doc = json.loads(LAYOUT.read_text())
    assert sorted(_panels(doc["layout"])) == sorted(doc["configById"])


def test_the_layout_shows_only_topics_and_fields_lfcs_records():
    doc = json.loads(LAYOUT.read_text())
    config = doc["configById"]
    assert set(config["3D!lfcs"]["topics"]) <= set(TOPICS)
    for path in config["Plot!lfcs-nis"]["paths"]:
        topic, field = path["value"].split(".", 1)
        assert topic in TOPICS and field in STATS_SCHEMA["properties"], path
    assert config["RawMessages!lfcs-stats"]["topicPath"] in TOPICS
    # "publish pose" sends /initialpose (through a ROS 2 connection: foxglove_bridge)
    assert config["3D!lfcs"]["publish"]["poseTopic"] == "/initialpose"
    assert not re.search(r"\d+\.\d+\.\d+\.\d+", LAYOUT.read_text())   # no address in it
