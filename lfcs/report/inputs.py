"""Reading the inputs of ``lfcs report``: validated models, hashes, one-line errors.

Each reader returns the validated content and an
:class:`~lfcs.report.model.InputFile` (path, SHA-256, size, the command line
and lfcs version the file records).  A malformed file is an
:class:`~lfcs.errors.InputError` naming it; the cell count and coordinates
of an audit are held to the ``audit_cells`` and ``map_extent`` limits
(:mod:`lfcs.limits`) before anything is drawn.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from lfcs.errors import InputError
from lfcs.report.model import InputFile
from lfcs.io.files.jsonfile import load_json, validate_model
from lfcs.limits import check_extent, check_limit

__all__ = ["file_sha256", "read_audit_input", "read_evaluation_input", "read_trajectory_input",
           "read_signoff_input"]

_PER_CELL = ("x", "y", "class_", "min_eigenvalue", "mean_min_eigenvalue", "weak_direction_deg",
             "weak_std", "std_x", "std_y", "std_theta", "n_lines", "observable_headings",
             "eigenvalues", "weakest_eigenvector")


def file_sha256(path) -> tuple[str, int]:
    """SHA-256 (hex) and size in bytes of a file, read in blocks."""
    digest, size = hashlib.sha256(), 0
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                digest.update(block)
                size += len(block)
    except OSError as exc:
        raise InputError(path, f"cannot read: {exc.strerror or exc}") from None
    return digest.hexdigest(), size


def _document(path: Path, fmt: str, version, writer: str) -> dict:
    """The parsed JSON of a report, its format and version (an int, or a tuple of those
    read) checked first (clear errors)."""
    data = load_json(path)
    if not isinstance(data, dict) or data.get("format") != fmt:
        raise InputError(path, f"not an {fmt} report (the JSON of {writer})")
    versions = version if isinstance(version, tuple) else (version,)
    if data.get("version") not in versions:
        said = " or ".join(map(str, versions))
        raise InputError(path, f"{fmt} report version {data.get('version')!r}; lfcs report "
                               f"reads version {said} (re-run {writer} to write it)")
    return data


def _check_view(path, view, where: str) -> None:
    pc = view.per_cell
    n = len(pc.x)
    for name in _PER_CELL:
        if len(getattr(pc, name)) != n:
            raise InputError(path, f"{where}per_cell.{name.rstrip('_')} has "
                                   f"{len(getattr(pc, name))} values, per_cell.x {n}")
    if any(v is None for v in pc.x) or any(v is None for v in pc.y):
        raise InputError(path, f"{where}per_cell: a cell has no x or y")
    check_limit(path, "audit_cells", n, f"{where}per_cell")
    check_extent(path, np.column_stack([pc.x, pc.y]) if n else np.zeros((0, 2)))
    if view.faces is not None:
        f = view.faces
        if not len(f.layer) == len(f.transparent) == len(f.segments):
            raise InputError(path, f"{where}faces: segments, layer and transparent differ "
                                   "in length")
        check_extent(path, np.asarray(f.segments, float).reshape(-1, 2))


def read_audit_input(path) -> tuple:
    """``(AuditReportModel, InputFile)`` of an ``lfcs audit --json`` report (version 3)."""
    from lfcs.io.results.audit_outputs import AuditReportModel

    path = Path(path)
    model = validate_model(AuditReportModel, _document(path, "lfcs-audit", 3, "lfcs audit"), path)
    _check_view(path, model, "")
    for k, other in enumerate(model.other_heights):
        _check_view(path, other, f"other_heights[{k}].")
    heights = [model.summary.height, *(o.height for o in model.other_heights)]
    if len(set(heights)) != len(heights):
        raise InputError(path, "other_heights repeats a height")
    return model, _input(path, "audit", model.command, model.lfcs_version)


def read_evaluation_input(path) -> tuple:
    """``(EvaluationReport, InputFile)`` of an ``lfcs evaluate --json`` report (version 2 or 3)."""
    from lfcs.io.results.evaluation_json import EvaluationReport

    path = Path(path)
    doc = _document(path, "lfcs-evaluation", (2, 3), "lfcs evaluate")
    model = validate_model(EvaluationReport, doc, path)
    return model, _input(path, "evaluation", model.command, model.lfcs_version)


def read_signoff_input(path) -> tuple:
    """``(SignoffReport, InputFile)`` of an ``lfcs signoff --json`` report (version 2).

    Its rows must be the grid of its heights and crowds, each once, each with
    scans; their scans are held to the ``sim_scans`` limit, as ``lfcs signoff``.
    """
    from lfcs.io.results.signoff_json import SignoffReport

    path = Path(path)
    model = validate_model(SignoffReport, _document(path, "lfcs-signoff", 2, "lfcs signoff"),
                           path)
    s = model.setup
    keys = [(r.height_m, r.people) for r in model.rows]
    if len(set(keys)) != len(keys):
        raise InputError(path, "rows repeat a height and crowd")
    if set(keys) != {(h, p) for h in s.heights_m for p in s.people}:
        raise InputError(path, "rows are not one per height and crowd of setup.heights_m and "
                               "setup.people")
    if any(r.scans == 0 for r in model.rows):
        raise InputError(path, "a row has no scans")
    check_limit(path, "sim_scans", sum(r.scans for r in model.rows), "scans of the rows")
    if model.best_height_m is not None and model.best_height_m not in s.heights_m:
        raise InputError(path, f"best_height_m {model.best_height_m:g} is not one of "
                               "setup.heights_m")
    return model, _input(path, "signoff", model.command, model.lfcs_version)


def read_trajectory_input(path) -> tuple:
    """``(columns, InputFile)`` of a trajectory CSV (``lfcs run --out``)."""
    from lfcs.io.trajectories.trajectory import read_trajectory

    path = Path(path)
    if path.is_dir():
        raise InputError(path, "is a directory, expected a trajectory CSV")
    columns = read_trajectory(path)
    if not len(columns["t"]):
        raise InputError(path, "the trajectory has no rows")
    if not np.isfinite(columns["t"]).all():
        raise InputError(path, "non-finite time in the trajectory")
    return columns, _input(path, "trajectory", (), None)


def _input(path: Path, kind: str, command, version) -> InputFile:
    digest, size = file_sha256(path)
    return InputFile(str(path), kind, digest, size, tuple(command), version)
