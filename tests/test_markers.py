"""Every test that reads ../shared/data carries ``@pytest.mark.realdata``; markers are declared."""

from __future__ import annotations

import ast

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from conftest import ROOT

DATA_NAMES = {"shared_file", "SHARED_DATA", "shared"}


def _marks(node: ast.FunctionDef) -> set[str]:
    names = set()
    for dec in node.decorator_list:
        target = dec.func if isinstance(dec, ast.Call) else dec
        if isinstance(target, ast.Attribute) and isinstance(target.value, ast.Attribute) \
                and target.value.attr == "mark":
            names.add(target.attr)
    return names


def _reads_shared(node: ast.FunctionDef, data_fixtures: set[str]) -> bool:
    params = {a.arg for a in node.args.args}
    if params & (data_fixtures | {"shared"}):
        return True
    return any(isinstance(n, ast.Name) and n.id in DATA_NAMES - {"shared"}
               for n in ast.walk(node))


def _functions(tree):
    return [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)]


def test_every_real_data_test_is_marked_realdata():
    unmarked, found = [], 0
    for path in sorted((ROOT / "tests").glob("test_*.py")):
        tree = ast.parse(path.read_text())
        module_marks = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)
                        and n.id == "pytestmark"}
        fixtures = {f.name for f in _functions(tree) if "fixture" in ast.unparse(f.decorator_list)
                    if f.decorator_list and _reads_shared(f, set())}
        for f in _functions(tree):
            if not f.name.startswith("test_") or not _reads_shared(f, fixtures):
                continue
            found += 1
            if "realdata" not in _marks(f) and not module_marks:
                unmarked.append(f"{path.name}::{f.name}")
    assert found >= 19  # the check is looking at something
    assert unmarked == [], unmarked


def test_markers_used_are_declared():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]
    declared = {m.split(":")[0] for m in config["markers"]}
    used = set()
    for path in (ROOT / "tests").glob("test_*.py"):  # decorators and pytest.param(marks=...)
        used |= {n.attr for n in ast.walk(ast.parse(path.read_text()))
                 if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Attribute)
                 and n.value.attr == "mark"}
    used -= {"parametrize", "skipif", "skip", "xfail", "filterwarnings", "usefixtures"}
    assert used <= declared, used - declared
    assert declared <= used, f"declared but never used: {declared - used}"
