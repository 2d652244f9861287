"""The house rules a newcomer can check: layering, module and function sizes, the layout table.

Run alone with ``python -m pytest tests/test_layering.py``.

* The numeric core (the shared primitives at the top of :mod:`lfcs` and the
  domain subpackages) never imports the CLI, the built-in plugins, the plugin
  manager, pluggy, click or rich; it imports :mod:`lfcs.io` only where a file
  is its input (:data:`CORE_IO_ALLOWED`).
* :mod:`lfcs.io` never imports the CLI, the plugin layer (:mod:`lfcs.plugins`, the built-ins
  included) or pluggy.
* No module over 400 lines; no function over 60 lines outside the compiled
  kernels; at most 12 modules at the top of :mod:`lfcs`, at most 15 in any
  folder but ``cli/``.
* No import circle among lfcs modules, counting imports inside functions; no
  module imports another module's private (``_x``) name.
* The README's layout table names every folder of the package and nothing
  that does not exist.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "lfcs"

CORE_TOP = {"geometry", "noise", "errors", "linemap", "features", "gating", "models", "parallel"}
CORE_PACKAGES = {"mapping", "scans", "localization", "audit", "paper", "kernels", "simulation"}
FORBIDDEN_IN_CORE = ("lfcs.cli", "lfcs.plugins",
                     "lfcs.facade", "pluggy", "click", "rich")
FORBIDDEN_IN_IO = ("lfcs.cli", "lfcs.plugins", "pluggy")
#: core module -> the io modules it may import (a file is its input)
CORE_IO_ALLOWED = {
    "lfcs.mapping.layers": {"lfcs.io.files.jsonfile"},          # the layer config file
    "lfcs.localization.config": {"lfcs.io.files.jsonfile"},     # the pipeline config file
}
MAX_MODULE_LINES = 400
MAX_FUNCTION_LINES = 60


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        yield ".".join(parts), path


def _imports(path: Path) -> set[str]:
    """Every module an ``import`` anywhere in the file names (functions included)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names)
    return names


def _module_of(name: str) -> str:
    """The module an imported dotted name lives in (``pkg.mod.func`` -> ``pkg.mod``)."""
    while name not in MODULE_NAMES and "." in name:
        name = name.rsplit(".", 1)[0]
    return name


def _is_core(module: str) -> bool:
    parts = module.split(".")
    return len(parts) > 1 and (parts[1] in CORE_PACKAGES or
                               (len(parts) == 2 and parts[1] in CORE_TOP))


def _hits(imported: set[str], prefixes) -> list[str]:
    return sorted(n for n in imported if any(n == p or n.startswith(p + ".") for p in prefixes))


MODULES = list(_modules())
MODULE_NAMES = {m for m, _ in MODULES}


@pytest.mark.parametrize("module, path", [m for m in MODULES if _is_core(m[0])],
                         ids=lambda v: v if isinstance(v, str) else "")
def test_core_never_imports_the_cli_plugins_or_pluggy(module, path):
    imported = _imports(path)
    assert _hits(imported, FORBIDDEN_IN_CORE) == [], module
    io_used = {_module_of(n) for n in _hits(imported, ["lfcs.io"])} - {"lfcs.io"}
    assert io_used <= CORE_IO_ALLOWED.get(module, set()), module


@pytest.mark.parametrize("module, path", [m for m in MODULES if m[0].startswith("lfcs.io")],
                         ids=lambda v: v if isinstance(v, str) else "")
def test_io_never_imports_the_cli_builtins_or_pluggy(module, path):
    assert _hits(_imports(path), FORBIDDEN_IN_IO) == [], module


def test_the_rule_catches_a_violation(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("def f():\n    from lfcs.cli.options import CliState\n    import pluggy\n")
    assert _hits(_imports(bad), FORBIDDEN_IN_CORE) == ["lfcs.cli.options",
                                                      "lfcs.cli.options.CliState", "pluggy"]


def test_no_module_is_over_400_lines():
    long = {m: n for m, p in MODULES if (n := len(p.read_text().splitlines())) > MAX_MODULE_LINES}
    assert long == {}


def _long_functions(path: Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            length = node.end_lineno - node.lineno + 1
            if length > MAX_FUNCTION_LINES:
                yield f"{node.name} ({length} lines)"


def test_no_function_is_over_60_lines_outside_the_kernels():
    long = {m: list(_long_functions(p)) for m, p in MODULES if not m.startswith("lfcs.kernels")}
    assert {m: f for m, f in long.items() if f} == {}


def test_readme_layout_table_matches_the_folders():
    readme = (ROOT / "README.md").read_text()
    table = readme.split("## Layout", 1)[1].split("\n## ", 1)[0]
    named = set(re.findall(r"^\| `([\w./-]+/)` \|", table, re.M))  # the first column
    assert named, "no layout table"
    for folder in named:
        assert (ROOT / folder).is_dir(), f"README layout names {folder}, which does not exist"
    packages = {f"lfcs/{p.parent.relative_to(PACKAGE)}/" for p in PACKAGE.glob("*/__init__.py")}
    assert packages <= named, f"README layout misses {sorted(packages - named)}"


@pytest.mark.parametrize("module, path", [m for m in MODULES if m[0].startswith("lfcs.testing")],
                         ids=lambda v: v if isinstance(v, str) else "")
def test_the_testing_kit_never_imports_the_cli(module, path):
    """The conformance kit drives the installed command (its entry point), not cli modules."""
    assert _hits(_imports(path), ["lfcs.cli"]) == [], module


def _private_imports(path: Path, module: str) -> list[str]:
    """``module.name`` of every private name (``_x``) the file imports from another lfcs module,
    and every private module (``pkg._x``) it imports from outside ``pkg``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for name in names:
            if not name.startswith("lfcs."):
                continue
            parts = name.split(".")
            for i, part in enumerate(parts[1:], 1):
                owner = ".".join(parts[:i])      # the package or module that holds ``part``
                private = part.startswith("_") and not part.startswith("__")
                inside = module == owner or module.startswith(owner + ".")
                if private and not inside:
                    found.append(".".join(parts[:i + 1]))
                    break
    return sorted(set(found))


def test_no_module_imports_another_modules_private_name():
    found = {m: hits for m, p in MODULES if (hits := _private_imports(p, m))}
    assert found == {}


def test_the_private_rule_catches_a_violation(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("from lfcs.io.logs.rosbag import _open_reader\n"
                   "from lfcs.testing._base import fail\n")
    assert _private_imports(bad, "lfcs.io.logs.counting") == [
        "lfcs.io.logs.rosbag._open_reader", "lfcs.testing._base"]
    # a package's private module is the package's own business
    assert _private_imports(bad, "lfcs.testing._files") == ["lfcs.io.logs.rosbag._open_reader"]


def _root_constants() -> set[str]:
    """Names ``lfcs/__init__.py`` assigns before its first import (``__version__``): Python
    runs the root package before any lfcs module, so taking one of them closes no circle."""
    names = set()
    for node in ast.parse((PACKAGE / "__init__.py").read_text()).body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            break
        if isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names


def _lfcs_edges(path: Path, module: str, modules: set[str], constants=frozenset()) -> set[str]:
    """The lfcs modules the file imports anywhere (functions included): ``from pkg import mod``
    names ``pkg.mod``, ``from pkg.mod import name`` names ``pkg.mod``."""
    def owner(name):
        while name not in modules and "." in name:
            name = name.rsplit(".", 1)[0]
        return name

    edges = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            edges.update(owner(a.name) for a in node.names if a.name.split(".")[0] == "lfcs")
        elif (isinstance(node, ast.ImportFrom) and node.level == 0 and node.module
              and node.module.split(".")[0] == "lfcs"):
            for a in node.names:
                full = f"{node.module}.{a.name}"
                if full in modules:
                    edges.add(full)
                elif not (node.module == "lfcs" and a.name in constants):
                    edges.add(owner(node.module))
    return edges - {module}


def _find_cycle(graph: dict[str, set[str]]) -> list[str]:
    """One import circle of ``graph`` as ``[a, b, ..., a]``, or ``[]`` (iterative DFS)."""
    state = dict.fromkeys(graph, 0)                 # 0 new, 1 on the path, 2 done
    for start in sorted(graph):
        if state[start]:
            continue
        path, stack = [start], [iter(sorted(graph[start]))]
        state[start] = 1
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                stack.pop()
            elif state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            elif state.get(nxt) == 0:
                state[nxt] = 1
                path.append(nxt)
                stack.append(iter(sorted(graph[nxt])))
    return []


def test_no_import_circle_among_lfcs_modules_counting_function_local_imports():
    constants = _root_constants()
    graph = {m: _lfcs_edges(p, m, MODULE_NAMES, constants) for m, p in MODULES}
    assert _find_cycle(graph) == [], "import circle: " + " -> ".join(_find_cycle(graph))


def test_the_circle_rule_catches_a_function_local_circle(tmp_path):
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("from lfcs.b import g\n")
    b.write_text("def g():\n    from lfcs import a\n")
    modules = {"lfcs", "lfcs.a", "lfcs.b"}
    graph = {"lfcs": set(), "lfcs.a": _lfcs_edges(a, "lfcs.a", modules),
             "lfcs.b": _lfcs_edges(b, "lfcs.b", modules)}
    assert _find_cycle(graph) == ["lfcs.a", "lfcs.b", "lfcs.a"]
    assert "__version__" in _root_constants()


MAX_FLAT_MODULES = 12     # modules directly in lfcs/ (its __init__ counted)
MAX_FOLDER_MODULES = 15   # modules in any other folder but cli/ (one module per command)


def test_the_package_top_holds_at_most_12_modules():
    flat = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(flat) <= MAX_FLAT_MODULES, flat


def test_no_folder_but_cli_holds_more_than_15_modules():
    folders = {p.parent for p in PACKAGE.rglob("*.py")} - {PACKAGE, PACKAGE / "cli"}
    crowded = {str(f.relative_to(ROOT)): n for f in folders
               if (n := len(list(f.glob("*.py")))) > MAX_FOLDER_MODULES}
    assert crowded == {}
