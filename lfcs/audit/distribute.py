"""Running an audit over cell blocks, in this process, in local worker processes or on
a Dask cluster.

Cells are grouped into spatial blocks (:func:`lfcs.audit.visibility.cell_blocks`);
each block is independent (visibility, observations, per-heading results), so
chunks of blocks go to the executor of :mod:`lfcs.parallel` (``jobs`` local
processes or a Dask ``scheduler``).  Results are put back in cell order: the
output does not depend on the executor.
"""

from __future__ import annotations

import numpy as np

from lfcs.audit.observability import (AuditOptions, HeadingResults, heading_results,
                                      portion_observations)
from lfcs.audit.sensor import SensorModel
from lfcs.audit.visibility import Pieces, block_portions, cell_blocks, occluder_pieces
from lfcs.linemap import LineMap
from lfcs.parallel import iter_results

__all__ = ["audit_cells", "run_block", "concatenate_results"]

_FIELDS = ("information", "posterior", "n_lines", "spread", "rank", "klass")


def run_block(cells, pieces: Pieces, sensor: SensorModel, options: AuditOptions,
              map_covariance=None) -> HeadingResults:
    """Visibility, extracted lines and per-heading results of one block of cells.

    Parameters
    ----------
    cells : ndarray, shape (C, 2)
        Metres.
    pieces : Pieces
        Candidate occluders of the block.
    sensor : SensorModel
    options : AuditOptions
    map_covariance : ndarray, shape (N, 2, 2), optional
        ``LineMap.covariance`` (used when ``options.map_covariance``).

    Returns
    -------
    HeadingResults
        For ``cells`` in order.
    """
    portions = block_portions(cells, pieces, sensor.max_range, occlusion=options.occlusion)
    obs = portion_observations(portions, sensor, options.min_points)
    return heading_results(obs, len(cells), sensor.n_headings, options, cells=cells,
                           map_covariance=map_covariance)


def concatenate_results(parts) -> HeadingResults:
    """Join per-block results along the cell axis."""
    parts = list(parts)
    return HeadingResults(*(np.concatenate([getattr(p, k) for p in parts]) for k in _FIELDS))


def _run_chunk(args):
    chunk, sensor, options, map_cov = args
    return [run_block(cells, pieces, sensor, options, map_cov) for cells, pieces in chunk]


def _chunks(tasks, jobs: int):
    size = max(1, len(tasks) // (4 * jobs))
    return [tasks[i:i + size] for i in range(0, len(tasks), size)]


def audit_cells(linemap: LineMap, cells, sensor: SensorModel,
                options: AuditOptions = AuditOptions(), *, jobs: int = 1, scheduler=None,
                progress=None, cells_per_block: int = 128) -> HeadingResults:
    """Per-heading observability of ``cells`` against the faces of ``linemap``.

    Parameters
    ----------
    linemap : LineMap
        Faces of the scanning plane (``at_height`` already applied).
    cells : array_like, shape (C, 2)
        Sensor positions, metres.
    sensor : SensorModel
    options : AuditOptions
    jobs : int
        Worker processes (1: run here).
    scheduler : str, optional
        A Dask scheduler's address: the chunks run on its cluster (:mod:`lfcs.parallel`).
    progress : callable, optional
        ``progress(n_cells_done)`` after each chunk.
    cells_per_block : int

    Returns
    -------
    HeadingResults
        In the order of ``cells``.
    """
    cells = np.asarray(cells, float).reshape(-1, 2)
    pieces = occluder_pieces(linemap)
    blocks = cell_blocks(cells, pieces, sensor.max_range, cells_per_block=cells_per_block)
    tasks = [(cells[m], pieces.take(c)) for m, c in blocks]
    chunks = _chunks(tasks, 4 if scheduler is not None else max(1, jobs))
    map_cov = linemap.covariance if options.map_covariance else None
    outputs = iter_results(_run_chunk, [(chunk, sensor, options, map_cov) for chunk in chunks],
                           jobs=jobs, scheduler=scheduler)
    parts = _collect(outputs, chunks, progress)
    if not parts:
        return _empty(sensor.n_headings)
    joined = concatenate_results(parts)
    order = np.concatenate([m for m, _ in blocks])
    inverse = np.empty_like(order)
    inverse[order] = np.arange(order.size)
    return HeadingResults(*(getattr(joined, k)[inverse] for k in _FIELDS))


def _collect(outputs, chunks, progress):
    parts = []
    for chunk, out in zip(chunks, outputs):
        parts.extend(out)
        if progress is not None:
            progress(sum(len(c) for c, _ in chunk))
    return parts


def _empty(n_headings: int) -> HeadingResults:
    return HeadingResults(np.zeros((0, n_headings, 3, 3)), np.zeros((0, n_headings, 3, 3)),
                          np.zeros((0, n_headings), int), np.zeros((0, n_headings)),
                          np.zeros((0, n_headings), int), np.zeros((0, n_headings), int))
