"""The warm-up (:mod:`lfcs.testing.warmup`, run by ``conftest.py`` before the session)
compiles every kernel module of :mod:`lfcs.kernels`, so that no test pays for compiling.

The warm stamp lists the kernels the cache held when the warm-up ended (it empties the
cache first); every ``@njit`` function of ``lfcs/kernels/*.py`` must be among them, or
be listed below with the reason no command runs it.  A kernel that gains a signature
after the warm-up is named at the end of the session (``conftest.pytest_sessionfinish``).
"""

from __future__ import annotations

import ast
import os

import pytest

from conftest import ROOT

KERNELS = ROOT / "lfcs" / "kernels"

#: "module.function" of a kernel no lfcs command runs -> why the warm-up leaves it out
NOT_WARMED = {
    "raycast.cast_kernel": "the brute-force reference of cast_culled: only "
                           "tests/test_simulation_raycast.py calls it",
}

jit_only = pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"),
                              reason="nothing compiles as pure Python")


def _is_njit(decorator) -> bool:
    target = decorator.func if isinstance(decorator, ast.Call) else decorator
    name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
    return name in ("njit", "jit")


def njit_functions() -> dict[str, str]:
    """``{"module.function": module}`` of every compiled function of lfcs/kernels."""
    out = {}
    for path in sorted(KERNELS.glob("*.py")):
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.FunctionDef) and any(map(_is_njit, node.decorator_list)):
                out[f"{path.stem}.{node.name}"] = path.stem
    return out


def not_warmed(index_files) -> tuple[set[str], set[str]]:
    """The kernel modules and the functions (outside :data:`NOT_WARMED`) missing from
    ``index_files`` (numba's ``<module>.<function>-<line>.pyXY.nbi``)."""
    warmed = {name.split(".py")[0].rsplit("-", 1)[0] for name in index_files}
    functions = njit_functions()
    modules = {m for m in functions.values()} - {f.split(".")[0] for f in warmed}
    missing = {f for f in functions if f not in warmed and f not in NOT_WARMED}
    return modules, missing


def test_every_kernel_module_has_compiled_functions():
    functions = njit_functions()
    assert len(set(functions.values())) >= 10, functions   # the walk finds the kernels
    assert set(NOT_WARMED) <= set(functions), "NOT_WARMED names a kernel that is gone"


def test_a_warm_up_that_misses_a_module_is_caught():
    everything = [f"{f}-1.py311.nbi" for f in njit_functions()]
    assert not_warmed(everything) == (set(), set())
    without = [name for name in everything if not name.startswith("envelope.")]
    modules, missing = not_warmed(without)
    assert modules == {"envelope"} and "envelope.covered_fraction" in missing


@jit_only
def test_the_warm_up_compiled_every_kernel():
    from lfcs import kernels
    from lfcs.testing.warmup import MAPS, recipe

    # the warm-up runs on the bundled walk; the repo always holds it (test_maps_generate)
    assert (MAPS / "office-walk.jsonl.gz").is_file(), f"{MAPS}/office-walk.jsonl.gz missing"
    stamp = kernels.warm_stamp()
    assert stamp is not None and stamp[0] == recipe(), \
        "the kernel cache was not warmed by this lfcs.testing.warmup (conftest runs it)"
    modules, missing = not_warmed(stamp[1])
    assert not modules, f"the warm-up compiles nothing of lfcs/kernels/{sorted(modules)}"
    assert not missing, (f"the warm-up does not compile {sorted(missing)}: add a command "
                         "that runs them to lfcs/testing/warmup.py (or list them in NOT_WARMED)")
    warmed = {name.split(".py")[0].rsplit("-", 1)[0] for name in stamp[1]}
    assert not warmed & set(NOT_WARMED), "NOT_WARMED names a kernel the warm-up compiles"
