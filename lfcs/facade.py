"""The public entry points that tie the plugin layer to the numeric core.

:func:`localize` is what ``lfcs run`` calls, and what a live loop (a ROS 2
node, a robot's own process) calls with its own event stream: events in,
estimates out, one per scan, with the components of a pipeline config
taken from the plugin registries.
"""

from __future__ import annotations

from typing import Iterable, Iterator

from lfcs.linemap import LineMap
from lfcs.localization.config import PipelineConfig
from lfcs.localization.pipeline import Estimate, Pipeline, RunStats

__all__ = ["localize"]


def localize(linemap: LineMap, events: Iterable, config: PipelineConfig | None = None, *,
             registries=None, initial_pose=None, initial_cov=None, global_start: bool = False,
             stats: RunStats | None = None, config_source=None,
             log_name=None, keep_detail: bool = False) -> Iterator[Estimate]:
    """Localize along ``events`` against ``linemap``: a generator of estimates.

    Parameters
    ----------
    linemap : LineMap
        The map, already cut at the scanning height when needed
        (:meth:`LineMap.at_height`).
    events : iterable of OdometryEvent / ScanEvent
        Time-ordered; a live source may block between events.
    config : PipelineConfig, optional
        Every key is honoured (components, ``[ekf]``, ``[sensor]``,
        ``[monitor]``, ``[log] on_time_backwards``); default: all defaults.
    registries : lfcs.plugins.manager.Registries, optional
        Where components are found; default: every installed plugin.
    initial_pose : array_like, shape (3,), optional
        Map-frame start pose, metres and radians (default: the first
        odometry pose).
    initial_cov : array_like, shape (3, 3), optional
        Default: ``[ekf] initial_covariance``.
    global_start : bool
        No known start pose: re-localize globally from the map first
        (``[recovery]``, :mod:`lfcs.localization.recovery.recover`).
    stats : RunStats, optional
        Updated in place while the generator runs (counters of the run).
    config_source, log_name : str, optional
        Names for error messages (the config file, the log).
    keep_detail : bool
        Attach the scan, its lines and matches to every estimate
        (:class:`~lfcs.localization.records.ScanDetail`; for recordings).

    Yields
    ------
    Estimate
        The filter's state after each processed scan.
    """
    if registries is None:
        from lfcs.plugins.manager import load_registries

        registries = load_registries()
    pipeline = Pipeline.from_config(linemap, config or PipelineConfig(), registries,
                                    source=config_source, log_name=log_name,
                                    keep_detail=keep_detail)
    yield from pipeline.run(events, initial_pose=initial_pose, initial_cov=initial_cov,
                            stats=stats, global_start=global_start)
