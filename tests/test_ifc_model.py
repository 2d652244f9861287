"""lfcs.io.plans.ifc.model without ifcopenshell: the one-line error naming the extra."""

import sys

import pytest

from lfcs.errors import InputError
from lfcs.io.plans.ifc.model import require_ifcopenshell


def test_missing_ifcopenshell_names_the_extra(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "ifcopenshell", None)  # import fails as if not installed
    with pytest.raises(InputError) as err:
        require_ifcopenshell(tmp_path / "m.ifc")
    assert "lfcs[ifc]" in str(err.value) and "m.ifc" in str(err.value)
    assert "\n" not in str(err.value)


def test_missing_ifcopenshell_through_the_cli(tmp_path, cli):
    shadow = tmp_path / "shadow"
    shadow.mkdir()
    (shadow / "ifcopenshell.py").write_text("raise ImportError('not installed')\n")
    model = tmp_path / "m.ifc"
    model.write_text("ISO-10303-21;\nEND-ISO-10303-21;\n")
    res = cli("validate", model, env={"PYTHONPATH": str(shadow)})
    assert res.code == 2 and "lfcs[ifc]" in res.err and "m.ifc" in res.err, res
    assert "Traceback" not in res.err


def test_storey_option_on_a_drawing_is_refused(cli, tmp_path):
    plan = tmp_path / "p.json"
    plan.write_text('{"segments": [{"start": [0, 0], "end": [4, 0]}, '
                    '{"start": [4, 0], "end": [4, 3]}]}')
    res = cli("convert", plan, "-o", tmp_path / "o.json", "--storey", "0")
    assert res.code == 2 and "IFC" in res.err and "p.json" in res.err, res
    assert not (tmp_path / "o.json").exists()
