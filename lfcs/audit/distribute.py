"""Running an audit over cell blocks, in this process, in local worker processes or on
a Dask cluster.

Cells are grouped into spatial blocks (:func:`lfcs.audit.visibility.cell_blocks`)
with their candidate faces (those within range, from the face index of
:mod:`lfcs.audit.faceindex`); each block is independent (visibility,
observations, per-heading results), so chunks of blocks go to the executor of
:mod:`lfcs.parallel` (``jobs`` local processes or a Dask ``scheduler``).  A
chunk carries the cells of its blocks, the pieces its blocks need and each
block's indices into them (not a copy of the candidates per block), so the
memory of the tasks is that of the cells and pieces.  Results are put back in
cell order: the output does not depend on the executor.

A block's temporaries (tens of MB on a large plan) are freed and allocated
again by the next block; glibc returns the freed top of its heap to the
system in between, so the next block faults every page in again (measured
on the 168 x 93 m stand-in of ``benchmarks/bench_audit.py``: 2.0-2.8 s of
system time in an ``audit_cells`` of 7.4-8.5 s CPU).  :func:`_keep_heap_pad`
asks glibc to keep 64 MB of freed heap (``M_TOP_PAD``; a process-wide
setting, left alone when ``MALLOC_TOP_PAD_`` is set): the system time is
then nil, at the cost of up to 64 MB resident that would have been returned.
"""

from __future__ import annotations

import functools
import os
import sys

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


_M_TOP_PAD = -2  # glibc's mallopt parameter
_HEAP_PAD = 64 << 20  # bytes


@functools.cache
def _keep_heap_pad() -> bool:
    """Keep :data:`_HEAP_PAD` bytes of freed heap (glibc ``mallopt(M_TOP_PAD)``); once a process."""
    if not sys.platform.startswith("linux") or "MALLOC_TOP_PAD_" in os.environ:
        return False
    try:
        import ctypes

        return bool(ctypes.CDLL("libc.so.6").mallopt(_M_TOP_PAD, _HEAP_PAD))
    except (OSError, AttributeError):  # not glibc (musl has no mallopt)
        return False


def _run_chunk(args):
    _keep_heap_pad()  # in a worker process too
    cells, pieces, blocks, sensor, options, map_cov = args
    return [run_block(cells[rows], pieces.take(cand), sensor, options, map_cov)
            for rows, cand in blocks]


def _chunks(blocks, jobs: int):
    size = max(1, len(blocks) // (4 * jobs))
    return [blocks[i:i + size] for i in range(0, len(blocks), size)]


def _chunk_task(cells, pieces: Pieces, chunk):
    """Cells and pieces of a chunk of blocks, with each block's indices into them."""
    rows = np.concatenate([m for m, _ in chunk])
    used, inverse = np.unique(np.concatenate([c for _, c in chunk]), return_inverse=True)
    bounds = np.cumsum([0] + [len(m) for m, _ in chunk])
    split = np.cumsum([0] + [len(c) for _, c in chunk])
    local = [(np.arange(bounds[k], bounds[k + 1]), inverse[split[k]:split[k + 1]])
             for k in range(len(chunk))]
    return cells[rows], pieces.take(used), local


def audit_cells(linemap: LineMap, cells, sensor: SensorModel,
                options: AuditOptions = AuditOptions(), *, jobs: int = 1, scheduler=None,
                progress=None, cells_per_block: int = 128,
                index: str = "strtree") -> HeadingResults:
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
    index : str
        Kind of face index (:data:`lfcs.audit.faceindex.INDEXES`; ``"all"``:
        the unindexed reference computation).

    Returns
    -------
    HeadingResults
        In the order of ``cells``.
    """
    _keep_heap_pad()
    cells = np.asarray(cells, float).reshape(-1, 2)
    pieces = occluder_pieces(linemap)
    blocks = cell_blocks(cells, pieces, sensor.max_range, cells_per_block=cells_per_block,
                         index=index)
    chunks = _chunks(blocks, 4 if scheduler is not None else max(1, jobs))
    map_cov = linemap.covariance if options.map_covariance else None
    tasks = [(*_chunk_task(cells, pieces, chunk), sensor, options, map_cov) for chunk in chunks]
    outputs = iter_results(_run_chunk, tasks, jobs=jobs, scheduler=scheduler)
    out = _empty(sensor.n_headings, len(cells))
    for chunk, parts in zip(chunks, outputs):
        for (members, _), part in zip(chunk, parts):
            for k in _FIELDS:
                getattr(out, k)[members] = getattr(part, k)
        if progress is not None:
            progress(sum(len(m) for m, _ in chunk))
    return out


def _empty(n_headings: int, n_cells: int = 0) -> HeadingResults:
    """Results for ``n_cells`` cells to fill in (information and posterior zero)."""
    shape = (n_cells, n_headings)
    return HeadingResults(np.zeros(shape + (3, 3)), np.zeros(shape + (3, 3)),
                          np.zeros(shape, int), np.zeros(shape), np.zeros(shape, int),
                          np.zeros(shape, int))
