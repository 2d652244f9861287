"""One CLI vocabulary: every command that writes a file takes ``-o/--output``; angles in
degrees only where the option's name says ``-deg``; every physical option's help names
its unit; old names still accepted but not shown."""

import click
import pytest
from conftest import run_cli

from lfcs.cli.main import build_cli
from lfcs.cli.options import FiniteFloat

WRITES_NO_FILE = {"plugins", "validate", "schema", "layers"}


def _leaves(cmd, path=()):
    if isinstance(cmd, click.Group):
        for name, sub in sorted(cmd.commands.items()):
            yield from _leaves(sub, (*path, name))
    else:
        yield " ".join(path), cmd


LEAVES = list(_leaves(build_cli(block=[])))


@pytest.mark.parametrize("name, cmd", LEAVES, ids=[n for n, _ in LEAVES])
def test_every_command_that_writes_takes_o_output(name, cmd):
    if name.split()[0] in WRITES_NO_FILE or name.startswith("ros2"):
        return
    opts = {o for p in cmd.params if isinstance(p, click.Option) for o in p.opts}
    assert {"-o", "--output"} <= opts, name


@pytest.mark.parametrize("name, cmd", LEAVES, ids=[n for n, _ in LEAVES])
def test_degrees_only_where_the_name_says_deg_and_units_in_help(name, cmd):
    for p in cmd.params:
        if not isinstance(p, click.Option) or not isinstance(p.type, FiniteFloat):
            continue
        unit = p.type.unit.strip()
        if unit == "deg":
            assert any(o.endswith("-deg") for o in p.opts), (name, p.opts)
        if unit:
            words = {"m": ("metre",), "deg": ("degree",), "rad": ("radian",), "s": ("econd",),
                     "Hz": ("Hz",), "m/s": ("m/s",), "rad/m": ("radians per metre",)}
            assert any(w in (p.help or "") for w in words.get(unit, (unit,))), (name, p.opts)


def test_old_names_work_but_are_not_shown(tmp_path):
    help_text = run_cli("audit", "--help").out
    assert "--range-max" in help_text and "--max-range" not in help_text
    assert "--fov-deg" in help_text and "--fov " not in help_text
    run_help = run_cli("run", "--help").out
    assert "-o, --output" in run_help and "--out " not in run_help
    res = run_cli("run", "--map", tmp_path / "m.json", "--log", tmp_path / "l.clf", "--out",
                  tmp_path / "t.csv")  # the old name parses: the error is the missing map
    assert res.code == 2 and "m.json" in res.err and "no such option" not in res.err.lower()
