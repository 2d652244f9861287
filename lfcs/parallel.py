"""Map independent tasks over a :mod:`concurrent.futures` executor: here, local processes
or a Dask distributed cluster -- the one executor layer of lfcs.

Every sweep of lfcs (``lfcs paper experiments``, ``lfcs signoff``, the audit's cell
blocks) is a list of tasks that are pure functions of their arguments: each task
carries its own seed (derived from its index in the sweep), so the results are
the same whatever runs them and in whatever order the workers finish.  Results
come back in task order.

* ``jobs = 1``, no scheduler: run in this process (no pickling);
* ``jobs = N``: a :class:`~concurrent.futures.ProcessPoolExecutor` of ``N`` local
  processes;
* ``scheduler = "tcp://host:8786"``: the tasks go to a Dask distributed cluster
  through ``dask.distributed.Client(address).get_executor()`` (optional extra
  ``lfcs[dask]``).  A missing extra or an unreachable scheduler (after
  :func:`scheduler_timeout` seconds: :data:`SCHEDULER_TIMEOUT_S`, or
  ``LFCS_SCHEDULER_TIMEOUT``) is a one-line :class:`~lfcs.errors.ConfigError`.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Callable, Iterable, Iterator

from lfcs.errors import ConfigError

__all__ = ["SCHEDULER_TIMEOUT_S", "scheduler_timeout", "open_executor", "iter_results", "run_tasks",
           "check_executor_options"]

#: Seconds to wait for a Dask scheduler to answer before giving up.
SCHEDULER_TIMEOUT_S = 10.0


def scheduler_timeout() -> float:
    """Seconds to wait for a scheduler: ``LFCS_SCHEDULER_TIMEOUT`` when it is a positive
    number, else :data:`SCHEDULER_TIMEOUT_S`."""
    try:
        value = float(os.environ.get("LFCS_SCHEDULER_TIMEOUT", ""))
    except ValueError:
        return SCHEDULER_TIMEOUT_S
    return value if math.isfinite(value) and value > 0 else SCHEDULER_TIMEOUT_S


def check_executor_options(jobs: int, scheduler: str | None) -> None:
    """Refuse ``--jobs N`` (N > 1) together with ``--scheduler`` and an empty address."""
    if scheduler is None:
        return
    if not scheduler.strip():
        raise ConfigError(None, "--scheduler: empty address (e.g. tcp://host:8786)")
    if jobs > 1:
        raise ConfigError(None, "give --jobs or --scheduler, not both (a Dask cluster has "
                                "its own workers)")


def _dask_client(address: str, timeout: float):
    try:
        from distributed import Client
    except ImportError:
        raise ConfigError(None, "--scheduler needs Dask: install the optional extra "
                                "lfcs[dask] (pip install 'lfcs[dask]')") from None
    try:
        return Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        detail = " ".join(str(exc).split())[:160] or type(exc).__name__
        raise ConfigError(None, f"--scheduler {address}: cannot reach the Dask scheduler "
                                f"within {timeout:g} s ({detail})") from None


@contextmanager
def open_executor(jobs: int = 1, scheduler: str | None = None, *,
                  timeout: float | None = None) -> Iterator[Executor | None]:
    """The executor of ``jobs`` / ``scheduler``, or ``None`` for "run here".

    Parameters
    ----------
    jobs : int
        Local worker processes (1: this process).
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:port``); wins over ``jobs``.
    timeout : float, optional
        Seconds to wait for the scheduler (default :func:`scheduler_timeout`).

    Yields
    ------
    concurrent.futures.Executor or None
    """
    check_executor_options(1, scheduler)
    if scheduler is not None:
        client = _dask_client(scheduler, scheduler_timeout() if timeout is None else timeout)
        try:
            with client.get_executor() as executor:
                yield executor
        finally:
            client.close()
    elif jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as executor:
            yield executor
    else:
        yield None


def iter_results(fn: Callable, tasks: Iterable, *, jobs: int = 1,
                 scheduler: str | None = None) -> Iterator:
    """``fn(task)`` for every task, in task order, on the executor of ``jobs`` / ``scheduler``.

    ``fn`` and the tasks must be picklable for ``jobs > 1`` or a scheduler
    (top-level functions, :func:`functools.partial` of them).  A task's
    exception is raised here, as if the task had run in this process.
    """
    tasks = list(tasks)
    with open_executor(jobs, scheduler) as executor:
        if executor is None:
            for task in tasks:
                yield fn(task)
        else:
            yield from executor.map(fn, tasks)


def run_tasks(fn: Callable, tasks: Iterable, *, jobs: int = 1,
              scheduler: str | None = None) -> list:
    """All results of :func:`iter_results`, as a list in task order."""
    return list(iter_results(fn, tasks, jobs=jobs, scheduler=scheduler))
