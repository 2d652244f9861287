"""One strict base: every pydantic model of lfcs is a :class:`lfcs.models.StrictModel`
(unknown keys refused, floats finite) or is listed here with the reason it is not."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import ROOT

#: "module:Model" -> why it is not a StrictModel (or relaxes its config)
NOT_STRICT = {
    "lfcs.io.logs.jsonl_log:LogRecordModel":
        "a RootModel (a union of OdomRecord and ScanRecord, both StrictModel): pydantic "
        "refuses extra= on a RootModel, and its members refuse unknown keys and non-finite "
        "floats themselves",
}

#: imports every module of lfcs, then prints each pydantic model defined in lfcs that is
#: not a StrictModel with extra="forbid" and allow_inf_nan=False
_SCAN = """
import importlib, json, pkgutil
import pydantic
import lfcs
from lfcs.models import StrictModel

for info in pkgutil.walk_packages(lfcs.__path__, "lfcs."):
    importlib.import_module(info.name)

def subclasses(cls):
    for sub in cls.__subclasses__():
        yield sub
        yield from subclasses(sub)

found, loose = set(), set()
for cls in subclasses(pydantic.BaseModel):
    if not cls.__module__.startswith("lfcs.") or "[" in cls.__name__:
        continue
    name = f"{cls.__module__}:{cls.__qualname__}"
    found.add(name)
    config = cls.model_config
    if not (issubclass(cls, StrictModel) and config.get("extra") == "forbid"
            and config.get("allow_inf_nan") is False):
        loose.add(name)
print(json.dumps({"found": len(found), "loose": sorted(loose)}))
"""


def _scan() -> dict:
    proc = subprocess.run([sys.executable, "-c", _SCAN], capture_output=True, text=True,
                          cwd=ROOT, timeout=600, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.splitlines()[-1])


def test_every_model_is_strict_or_listed_with_a_reason():
    scan = _scan()
    assert scan["found"] > 50, scan   # the walk found the models (it imported lfcs)
    unlisted = [name for name in scan["loose"] if name not in NOT_STRICT]
    assert not unlisted, (f"{unlisted}: subclass lfcs.models.StrictModel (extra='forbid', "
                          "allow_inf_nan=False), or list the model in NOT_STRICT with why")
    stale = [name for name in NOT_STRICT if name not in scan["loose"]]
    assert not stale, f"{stale} are strict now (or gone): drop them from NOT_STRICT"
    assert all(reason.strip() for reason in NOT_STRICT.values())


def test_the_strict_base_refuses_unknown_keys_and_non_finite_floats():
    import pydantic
    import pytest

    from lfcs.models import StrictModel

    class Probe(StrictModel):
        x: float

    assert Probe(x=1.5).x == 1.5
    for bad in ({"x": float("nan")}, {"x": float("inf")}, {"x": 1.0, "y": 2}):
        with pytest.raises(pydantic.ValidationError):
            Probe(**bad)
