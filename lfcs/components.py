"""Contracts of the components plugins provide (typing Protocols).

Factories registered through :mod:`lfcs.plugins.hookspecs` take their validated
pydantic parameters and return an object honouring one of these protocols.
:mod:`lfcs.testing` checks a component against its contract.

All values are SI: metres, radians, seconds.  Components must not mutate
their inputs and must be deterministic for a given seed parameter.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Iterator, Protocol, runtime_checkable

import numpy as np

from lfcs.errors import LfcsError, PluginError
from lfcs.features import ObservedLines
from lfcs.linemap import LineMap
from lfcs.noise import PolarNoise
from lfcs.mapping.plan import Plan, PlanReadOptions
from lfcs.scans.scan import LaserScan, LogEvent

__all__ = [
    "Component",
    "ScanContext",
    "takes_context",
    "guarded_events",
    "PlanReader",
    "LogReader",
    "ScanFilter",
    "LineExtractor",
    "Matcher",
    "ObservationGate",
    "MotionModel",
]


@dataclass(frozen=True, eq=False)
class ScanContext:
    """What the pipeline knows when it hands a scan to a filter, extractor or matcher.

    A component receives it as the keyword ``context`` when its method takes
    one (a ``context`` parameter or ``**kwargs``); older components without
    it keep working unchanged.

    Attributes
    ----------
    t : float
        Scan time, seconds.
    sensor_pose : ndarray, shape (3,)
        Predicted *sensor* pose in the map (x, y metres; theta radians): the
        robot pose composed with the ``[sensor]`` mount, before this scan's
        correction.
    sensor_cov : ndarray, shape (3, 3)
        Its covariance (m², m·rad, rad²).
    linemap : LineMap
        The map at the scanning height (what the scan should see).
    noise : PolarNoise
        The sensor's range and bearing noise (``[sensor] sigma_range``,
        ``sigma_bearing``).
    motion : tuple of float or None
        ``(v, omega)`` of the sensor during the sweep (m/s, rad/s), when known.
    """

    t: float
    sensor_pose: np.ndarray
    sensor_cov: np.ndarray
    linemap: LineMap
    noise: PolarNoise
    motion: tuple | None = None


def takes_context(component, method: str) -> bool:
    """Whether ``component.method`` accepts the keyword ``context``."""
    import inspect

    try:
        params = inspect.signature(getattr(component, method)).parameters.values()
    except (TypeError, ValueError, AttributeError):
        return False
    return any(p.name == "context" or p.kind is p.VAR_KEYWORD for p in params)


@runtime_checkable
class PlanReader(Protocol):
    """Reads a floor plan file into a :class:`~lfcs.mapping.plan.Plan` (metres).

    ``read`` raises :class:`~lfcs.errors.InputError` naming the file on bad
    input and never modifies the file.
    """

    def read(self, path: Path, options: PlanReadOptions) -> Plan: ...


@runtime_checkable
class LogReader(Protocol):
    """Streams a log as time-ordered :class:`~lfcs.scans.scan.OdometryEvent` /
    :class:`~lfcs.scans.scan.ScanEvent` values, never loading the whole file."""

    def read(self, path: Path) -> Iterator[LogEvent]: ...


@runtime_checkable
class ScanFilter(Protocol):
    """Returns a filtered copy of a scan (invalid beams set to NaN).

    ``motion`` is the sensor's ``(v, omega)`` in m/s and rad/s during the
    sweep when known (for de-skewing), else ``None``.  A filter that declares
    ``context`` receives a :class:`ScanContext` (the map, the predicted pose).
    """

    def apply(self, scan: LaserScan, motion: tuple | None = None) -> LaserScan: ...


@runtime_checkable
class LineExtractor(Protocol):
    """Extracts oriented lines with ``(rho, alpha)`` covariances from a scan
    (sensor frame); one that declares ``context`` receives a :class:`ScanContext`."""

    def extract(self, scan: LaserScan) -> ObservedLines: ...


@runtime_checkable
class Matcher(Protocol):
    """Associates observed lines with map lines.

    ``prepare`` is called once per map (build spatial indexes there);
    ``match`` gets the predicted **sensor** pose and its covariance and
    returns ``(obs_index, map_index)`` int arrays of equal length; one that
    declares ``context`` receives a :class:`ScanContext` too.
    """

    def prepare(self, linemap: LineMap) -> object: ...

    def match(self, prepared: object, observed: ObservedLines, pose: np.ndarray,
              pose_cov: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


@runtime_checkable
class ObservationGate(Protocol):
    """Accepts or rejects an innovation ``nu`` (2,) with covariance ``S`` (2, 2)."""

    def accept(self, innovation: np.ndarray, innovation_cov: np.ndarray) -> bool: ...


@runtime_checkable
class MotionModel(Protocol):
    """Propagates the pose ``(x, y, theta)`` and its (3, 3) covariance from
    odometry pose ``odom_from`` to ``odom_to`` (odom frame).

    Optional (called when present; docs/plugins.md): ``alternatives``,
    ``heading_gross``, ``flipped`` (the gross-error component's predictions),
    ``gross_error(name)`` and ``sign_suspect``."""

    def predict(self, pose: np.ndarray, cov: np.ndarray, odom_from: np.ndarray,
                odom_to: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class Component:
    """One configured component: its name, kind, the plugin that provides it, the object.

    :meth:`call` is the one guard around every call into a plugin's code: an
    exception other than an :class:`~lfcs.errors.LfcsError` becomes a
    :class:`~lfcs.errors.PluginError` naming the plugin, the kind, the
    component, the exception type and (when a scan was involved) its time.
    """

    name: str
    kind: str
    plugin: str
    obj: Any

    def call(self, method: str, *args, t: float | None = None, **kwargs):
        """``obj.method(*args, **kwargs)``, guarded; ``t``: the scan time (s), if any."""
        try:
            return getattr(self.obj, method)(*args, **kwargs)
        except LfcsError:
            raise
        except Exception as exc:
            raise self.error(exc, t) from exc

    def error(self, exc: BaseException, t: float | None = None) -> PluginError:
        """The :class:`PluginError` for ``exc`` raised by this component."""
        at = "" if t is None else f" (scan at t={t:.6f} s)"
        return PluginError(self.plugin, f"{self.kind} {self.name!r} raised "
                                        f"{type(exc).__name__}: {exc}{at}")


def guarded_events(events: Iterable, reader: Component) -> Iterator:
    """Iterate a log reader's events; its crashes become :class:`PluginError`.

    ``reader`` is the reader's :class:`~lfcs.components.Component`;
    :class:`~lfcs.errors.LfcsError` (e.g. an InputError naming a truncated
    line) passes through unchanged.
    """
    it = iter(events)
    while True:
        try:
            event = next(it)
        except StopIteration:
            return
        except LfcsError:
            raise
        except Exception as exc:
            raise reader.error(exc) from exc
        yield event
