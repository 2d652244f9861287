"""The ScanContext: handed to the components that take it; the docs' people filter works."""

import re
import types

import numpy as np
import pytest
from conftest import ROOT

from lfcs.components import ScanContext, takes_context
from lfcs.testing import check_scan_filter

DOCS = ROOT / "docs" / "plugins.md"


def _docs_people_filter():
    """The people-filter plugin exactly as docs/plugins.md shows it, as a module."""
    text = DOCS.read_text()
    block = text.split("A map-aware people filter", 1)[1]
    code = re.search(r"```python\n(.*?)```", block, re.S).group(1)
    module = types.ModuleType("docs_people_filter")
    exec(compile(code, str(DOCS), "exec"), module.__dict__)
    return module


def test_only_components_that_declare_it_take_a_context():
    class Old:
        def apply(self, scan, motion=None):
            return scan

    class New:
        def apply(self, scan, motion=None, context=None):
            return scan

    assert not takes_context(Old(), "apply") and takes_context(New(), "apply")


def test_the_docs_people_filter_honours_the_kit():
    people = _docs_people_filter()
    check_scan_filter(people.PeopleFilter(people.PeopleFilterParams()))


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    from lfcs.io.logs.jsonl_log import read_jsonl_log
    from lfcs.mapping.convert import plan_to_linemap
    from lfcs.mapping.layers import read_layer_config
    from lfcs.io.plans.dxf_reader import read_dxf_plan
    from lfcs.mapping.plan import PlanReadOptions

    options = PlanReadOptions(layer_config=read_layer_config(ROOT / "maps" / "office-layers.toml"))
    linemap = plan_to_linemap(read_dxf_plan(ROOT / "maps" / "office.dxf", options))[0]
    events = list(read_jsonl_log(ROOT / "maps" / "office-walk.jsonl.gz"))
    truth = np.loadtxt(ROOT / "maps" / "office-walk-truth.csv", delimiter=",", skiprows=1)
    return linemap.at_height(2.0), events, truth


def _with_people(events):
    """A person 0.6 m in front of the laser on 25 beams of every scan."""
    from dataclasses import replace

    out = []
    for ev in events:
        if hasattr(ev, "scan"):
            r = ev.scan.ranges.copy()
            r[80:105] = np.minimum(r[80:105], 0.6)
            ev = replace(ev, scan=ev.scan.with_ranges(r))
        out.append(ev)
    return out


def _error(estimates, truth):
    t = np.array([e.t for e in estimates])
    idx = np.searchsorted(truth[:, 0], t)
    xy = np.array([[e.x, e.y] for e in estimates])
    return float(np.mean(np.hypot(*(xy - truth[idx, 1:3]).T)))


def test_the_docs_people_filter_receives_the_context_and_localizes_the_walk(
        walk, lfcs_registries, lfcs_run):
    linemap, events, truth = walk
    people = _docs_people_filter()
    seen = []
    original = people.PeopleFilter.apply

    def spy(self, scan, motion=None, context=None):
        seen.append(context)
        return original(self, scan, motion, context)

    people.PeopleFilter.apply = spy
    regs = lfcs_registries(people)
    crowded = _with_people(events)
    filters = [{"name": "range-gate"}, {"name": "people"}]
    with_filter, stats = lfcs_run(linemap, crowded, {"filters": filters}, registries=regs)
    without, _ = lfcs_run(linemap, crowded, {"filters": [{"name": "range-gate"}]},
                          registries=regs)
    assert all(isinstance(c, ScanContext) for c in seen) and len(seen) == stats.scans
    assert seen[0].linemap is not None and seen[0].sensor_pose.shape == (3,)
    assert stats.lost_scans == 0
    # the person's line is gone before extraction; the walls still hold the pose
    assert np.mean([e.n_extracted for e in with_filter]) < np.mean([e.n_extracted for e in without])
    assert _error(with_filter, truth) < 0.02
    assert abs(_error(with_filter, truth) - _error(without, truth)) < 0.002
