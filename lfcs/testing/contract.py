"""The bad-input contract of every command, checked in-process (no interpreter start-up).

Used by the regression and fuzz tests and by ``scripts/fuzz.py``; plugin
authors can check their own commands with it.

``run_inprocess("convert", plan, "-o", out)`` runs the installed ``lfcs`` command (its
entry point)
with captured stdout/stderr and returns a :class:`Outcome`; an exception
escaping ``main`` (a traceback for a user) is kept in ``Outcome.escaped``.
:func:`contract_violations` lists what breaks the promise of the README:
exit 0 or 2 (1 only for a failed check), one stderr line ``lfcs: error: ...``
on exit 2, no traceback, inputs unchanged, no output on failure, finite
numbers in JSON/CSV outputs.
"""

from __future__ import annotations

import contextlib
import faulthandler
import io
import json
import math
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


__all__ = ["Outcome", "run_inprocess", "snapshot", "contract_violations", "room_log", "room_map",
           "check_contract", "HANG_GUARD_S"]

#: hang guard of a command run by :func:`check_contract`, seconds: far above what any
#: bad input may cost (a command of the suite takes well under a minute on a quiet
#: machine once the kernels are compiled; ``benchmarks/bench_bad_input.py`` prints the
#: figures); past it the process prints every thread's traceback and exits
HANG_GUARD_S = 1800


@dataclass
class Outcome:
    code: int
    out: str
    err: str
    escaped: BaseException | None = None
    seconds: float = 0.0  #: CPU seconds of this process the command took (not wall time)
    args: list = field(default_factory=list)

    def __repr__(self):
        return (f"Outcome(code={self.code}, args={self.args!r}, out={self.out[-300:]!r}, "
                f"err={self.err[-500:]!r}, escaped={self.escaped!r})")


def _lfcs_command():
    """The ``lfcs`` command as installed (its ``console_scripts`` entry point): the kit
    drives the CLI as a user's shell does, through its one public entry, and imports none
    of its modules itself."""
    from importlib.metadata import entry_points

    found = entry_points(group="console_scripts", name="lfcs")
    if not found:
        raise RuntimeError("the lfcs command is not installed (pip install -e .)")
    return next(iter(found)).load()


@contextlib.contextmanager
def _hang_guard(seconds: float | None):
    """Past ``seconds``, dump every thread's traceback on the real stderr and exit the
    process (a hang cannot be stopped otherwise: it may be in compiled code); ``None``:
    no guard."""
    stream = sys.__stderr__
    try:
        usable = seconds is not None and stream is not None and stream.fileno() >= 0
    except (OSError, ValueError, AttributeError):
        usable = False
    if not usable:
        yield
        return
    faulthandler.dump_traceback_later(seconds, exit=True, file=stream)
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()


def run_inprocess(*args, hang_guard: float | None = None) -> Outcome:
    """``lfcs ARGS`` in this process; never raises (``hang_guard``: see :data:`HANG_GUARD_S`;
    ``Outcome.seconds`` is the CPU time it took, a figure, not a limit)."""
    main = _lfcs_command()
    out, err = io.StringIO(), io.StringIO()
    argv = [str(a) for a in args]
    escaped, code = None, None
    t0 = time.process_time()  # CPU, not wall: the figure holds on a busy machine
    with _hang_guard(hang_guard), contextlib.redirect_stdout(out), \
            contextlib.redirect_stderr(err), warnings.catch_warnings():
        warnings.simplefilter("default")
        try:
            main(argv)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        except BaseException as exc:  # noqa: BLE001 -- a traceback for the user
            escaped, code = exc, -1
    return Outcome(code, out.getvalue(), err.getvalue(), escaped, time.process_time() - t0, argv)


def snapshot(paths) -> dict:
    """``{path: bytes}`` of every existing file under ``paths`` (directories walked)."""
    snap = {}
    for p in map(Path, paths):
        if p.is_dir():
            for child in sorted(p.rglob("*")):
                if child.is_file():
                    snap[child] = child.read_bytes()
        elif p.is_file():
            snap[p] = p.read_bytes()
    return snap


def _nonfinite_json(text: str) -> bool:
    bad = []
    json.loads(text, parse_constant=lambda name: bad.append(name))
    return bool(bad)


def _nonfinite_csv(text: str) -> bool:
    for cell in text.replace("\n", ",").split(","):
        try:
            if not math.isfinite(float(cell)):
                return True
        except ValueError:
            continue
    return False


def contract_violations(res: Outcome, before: dict, outputs, *, max_seconds=None) -> list[str]:
    """What ``res`` breaks; ``before`` is a :func:`snapshot` of the inputs.

    ``max_seconds``: a CPU bound for a long fuzz run (``scripts/fuzz.py --max-seconds``) to
    report slow cases by; the tests give none (speed lives in ``benchmarks/``).
    """
    problems = []
    lines = [line for line in res.err.splitlines() if line.strip()]
    if res.escaped is not None:
        problems.append(f"exception escaped: {type(res.escaped).__name__}: {res.escaped}")
    if res.code not in (0, 1, 2):
        problems.append(f"exit status {res.code}")
    if "Traceback" in res.err or "Traceback" in res.out:
        problems.append("traceback printed")
    if "lfcs: internal error:" in res.err:
        problems.append(f"internal error: {res.err.strip()[:300]}")
    if res.code == 2:
        if len(lines) != 1 or not lines[0].startswith("lfcs: error: "):
            problems.append(f"exit 2 without exactly one error line: {lines[:3]!r}")
    for path, data in before.items():
        if not path.exists() or path.read_bytes() != data:
            problems.append(f"input {path} modified")
    for out in map(Path, outputs):
        if res.code == 2 and out.exists() and out not in before:
            problems.append(f"output {out} left behind on failure")
        if res.code == 0 and out.is_file() and out not in before:
            text = out.read_bytes().decode("utf-8", "replace")
            if out.suffix == ".json" and _nonfinite_json(text):
                problems.append(f"non-finite number in {out}")
            if out.suffix == ".csv" and _nonfinite_csv(text):
                problems.append(f"non-finite number in {out}")
    if max_seconds is not None and res.seconds > max_seconds:
        problems.append(f"took {res.seconds:.1f} s of CPU (> {max_seconds} s)")
    return problems


def check_contract(args, inputs, outputs, *, expect=None,
                   hang_guard: float | None = HANG_GUARD_S) -> Outcome:
    """Run ``lfcs ARGS`` and assert the contract (and the exit status when ``expect``);
    no time limit but the hang guard (:data:`HANG_GUARD_S`)."""
    before = snapshot(inputs)
    res = run_inprocess(*args, hang_guard=hang_guard)
    problems = contract_violations(res, before, outputs)
    assert not problems, (problems, res)
    if expect is not None:
        assert res.code == expect, res
    return res


def room_log(path, scans=3):
    """A CARMEN log of a robot in front of three walls (180 beams, 1 deg)."""
    phi = np.linspace(-np.pi / 2, np.pi / 2, 180)
    with np.errstate(divide="ignore"):
        walls = np.minimum.reduce([np.where(np.cos(phi - a) > 1e-9, r / np.cos(phi - a), np.inf)
                                   for r, a in ((2.5, -np.pi / 2), (3.0, 0.0), (2.0, np.pi / 2))])
    rows = ["# synthetic room\n"]
    for k in range(scans):
        ranges = " ".join(f"{min(v, 50.0):.4f}" for v in walls)
        rows.append(f"ODOM 0 0 0 0 0 0 {10 + k:.2f} host 0\n")
        rows.append(f"FLASER 180 {ranges} 0 0 0 0 0 0 {10.5 + k:.2f} host 0\n")
    Path(path).write_text("".join(rows))
    return Path(path)


def room_map(path):
    """The simulator's room (10 x 8 m with a pillar) as a native map."""
    from lfcs.io.maps.mapjson import write_map
    from lfcs.simulation import simple as sm

    write_map(sm.room_map(), path)
    return Path(path)

