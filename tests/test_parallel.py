"""lfcs.parallel: the same results here, on local processes and on a Dask LocalCluster;
one-line errors for a missing extra, an unreachable scheduler and conflicting options."""

import functools
import json
import sys

import pytest

from conftest import assert_user_error
from lfcs.errors import ConfigError
from lfcs.parallel import check_executor_options, iter_results, open_executor, run_tasks


def _seeded(scale, index):
    """A task seeded by its index: three draws of its own generator."""
    import numpy as np

    return (scale * np.random.default_rng(index).normal(size=3)).tolist()


def test_results_do_not_depend_on_the_executor(dask_scheduler):
    fn = functools.partial(_seeded, 2.0)
    here = run_tasks(fn, range(7))
    assert here == [_seeded(2.0, i) for i in range(7)]
    assert run_tasks(fn, range(7), jobs=2) == here
    assert run_tasks(fn, range(7), scheduler=dask_scheduler) == here
    assert list(iter_results(fn, [], jobs=2)) == []


def _boom(x):
    from lfcs.errors import InputError

    raise InputError(f"plan{x}.dxf", f"bad task {x}")


def test_a_task_error_is_raised_here_unchanged(dask_scheduler):
    from lfcs.errors import InputError

    for kw in ({}, {"jobs": 2}, {"scheduler": dask_scheduler}):  # jobs 2: pickled back
        with pytest.raises(InputError, match="plan1.dxf: bad task 1") as info:
            run_tasks(_boom, [1, 2], **kw)
        assert info.value.path == "plan1.dxf" and info.value.problem == "bad task 1"


def test_unreachable_scheduler_is_one_error_after_the_timeout():
    with pytest.raises(ConfigError, match=r"tcp://127\.0\.0\.1:9: cannot reach the Dask "
                                          r"scheduler within 0\.5 s"):
        with open_executor(scheduler="tcp://127.0.0.1:9", timeout=0.5):
            pass


def test_missing_extra_names_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(ConfigError, match=r"lfcs\[dask\]"):
        run_tasks(abs, [1], scheduler="tcp://127.0.0.1:8786")


def test_option_conflicts():
    check_executor_options(4, None)
    check_executor_options(1, "tcp://h:1")
    with pytest.raises(ConfigError, match="not both"):
        check_executor_options(2, "tcp://h:1")
    with pytest.raises(ConfigError, match="empty"):
        check_executor_options(1, " ")


def test_audit_on_the_cluster_equals_local(cli, tmp_path, dask_scheduler):
    from lfcs.testing.contract import room_map

    m = room_map(tmp_path / "m.json")
    base = ["audit", m, "--resolution", "0.5", "-q", "--json"]
    one = cli(*base, tmp_path / "a.json")
    two = cli(*base, tmp_path / "b.json", "--jobs", "2")
    dask = cli(*base, tmp_path / "c.json", "--scheduler", dask_scheduler)
    assert one.code == two.code == dask.code == 0, (one, two, dask)
    a, b, c = (json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json", "c.json"))
    assert [d.pop("command")[-1] for d in (a, b, c)] == [str(tmp_path / "a.json"), "2",
                                                          dask_scheduler]
    assert a == b == c and a["summary"]["cells"] > 10  # the executor changes only the command
    assert_user_error(cli(*base, tmp_path / "d.json", "--jobs", "2", "--scheduler",
                          dask_scheduler), "--jobs or --scheduler")
    bad = cli(*base, tmp_path / "d.json", "--scheduler", "tcp://127.0.0.1:9",
              env={"LFCS_SCHEDULER_TIMEOUT": "0.5"})
    assert_user_error(bad, "cannot reach the Dask scheduler within 0.5 s")
    assert not (tmp_path / "d.json").exists()
