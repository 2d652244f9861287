"""The pipeline configuration (``lfcs run --config``): TOML, YAML or JSON.

Validated by pydantic with ``extra="forbid"``; each component's ``params``
are then validated against the parameter model its plugin registered, and an
error names the config file and the key path (``extractor.params.min_points``).
An unknown component name lists the available ones and suggests the closest.
The JSON Schema is ``schemas/lfcs-pipeline.v1.schema.json``; a documented
example with every default is ``maps/pipeline.toml``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from pydantic import Field, field_validator

from lfcs.components import Component, guarded_events
from lfcs.errors import InputError
from lfcs.io.files.jsonfile import load_structured, validate_model
from lfcs.localization.monitor import MonitorParams
from lfcs.localization.recovery.recover import RecoveryParams
from lfcs.models import StrictModel

__all__ = ["ComponentConfig", "LogConfig", "EkfConfig", "SensorConfig", "PipelineConfig",
           "Components", "load_config", "build_components", "make_log_reader", "open_log"]


class ComponentConfig(StrictModel):
    """A component by registered name, with its own parameters."""

    name: str = Field(description="registered component name")
    params: dict[str, Any] = Field(default_factory=dict,
                                   description="validated by the component's own model")


class ExtractorConfig(ComponentConfig):
    """The line extractor."""

    name: str = Field("split-and-merge", description="registered extractor name")


class MatcherConfig(ComponentConfig):
    """The data-association matcher."""

    name: str = Field("jcbb", description="registered matcher name (mahalanobis-nn: "
                      "per-line nearest neighbour)")


class GateConfig(ComponentConfig):
    """The observation gate applied before each line update."""

    name: str = Field("chi2", description="registered gate name")


class MotionConfig(ComponentConfig):
    """The odometry motion model."""

    name: str = Field("odometry", description="registered motion model name (diff-drive: "
                      "the quadratic model, over-confident at high scan rates)")


class LogConfig(StrictModel):
    """How the log is read."""

    reader: str | None = Field(None, description="log reader name (default: by file suffix)")
    params: dict[str, Any] = Field(default_factory=dict, description="log reader parameters")
    on_time_backwards: Literal["skip", "error"] = Field(
        "skip", description="an event older than the previous one: skip and count, or fail")
    time_offset: float | None = Field(
        None, allow_inf_nan=False, description="laser-odometry time offset, seconds: when set, "
        "each scan's odometry pose is interpolated from the odometry messages at its stamp + "
        "time_offset (default: the pose the log attaches to the scan)")


class SensorConfig(StrictModel):
    """The laser: its pose on the robot (robot frame, REP-103) and its noise."""

    x: float = Field(0.0, description="metres forward")
    y: float = Field(0.0, description="metres left")
    theta: float = Field(0.0, description="radians, counter-clockwise")
    sigma_range: float = Field(0.026, gt=0, le=10, description="range noise std, metres "
                               "(the sensor model handed to components in their context)")
    sigma_bearing: float = Field(float(np.deg2rad(0.125)), ge=0, le=0.5,
                                 description="bearing noise std, radians (0.125 deg)")


class EkfConfig(StrictModel):
    """Filter settings."""

    update: Literal["sequential", "batch"] = Field(
        "sequential", description="one Joseph update per matched line, or all at once")
    initial_covariance: list[float] | list[list[float]] = Field(
        [0.25, 0.25, 0.07], description="initial pose covariance: 3 variances (m^2, m^2, "
        "rad^2) or a 3x3 matrix")

    @field_validator("initial_covariance")
    @classmethod
    def _spd(cls, value):
        P = np.diag(value) if np.ndim(value) == 1 and len(value) == 3 else np.asarray(value, float)
        if P.shape != (3, 3) or not np.all(np.isfinite(P)):
            raise ValueError("must be 3 variances or a 3x3 matrix")
        if not np.allclose(P, P.T) or np.linalg.eigvalsh(0.5 * (P + P.T)).min() <= 0:
            raise ValueError("must be symmetric positive definite")
        return value

    def covariance(self) -> np.ndarray:
        """The initial covariance as a (3, 3) array."""
        v = self.initial_covariance
        return np.diag(v).astype(float) if np.ndim(v) == 1 else np.asarray(v, float)


class PipelineConfig(StrictModel):
    """The whole localization pipeline."""

    log: LogConfig = Field(default_factory=LogConfig)
    filters: list[ComponentConfig] = Field(
        default_factory=lambda: [ComponentConfig(name="range-gate")],
        description="scan filters, applied in order")
    extractor: ExtractorConfig = Field(default_factory=ExtractorConfig)
    matcher: MatcherConfig = Field(default_factory=MatcherConfig)
    gate: GateConfig = Field(default_factory=GateConfig)
    motion: MotionConfig = Field(default_factory=MotionConfig)
    ekf: EkfConfig = Field(default_factory=EkfConfig)
    sensor: SensorConfig = Field(default_factory=SensorConfig)
    monitor: MonitorParams = Field(default_factory=MonitorParams)
    recovery: RecoveryParams = Field(default_factory=RecoveryParams)


def load_config(path) -> PipelineConfig:
    """Read and validate a pipeline config file (``InputError`` naming it when bad)."""
    data = load_structured(path)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(path, "a pipeline config must be a table/mapping at the top level")
    return validate_model(PipelineConfig, data, path)


@dataclass
class Components:
    """The instantiated components of a config (:class:`~lfcs.components.Component` each)."""

    filters: list
    extractor: Component
    matcher: Component
    gate: Component
    motion: Component


def build_components(config: PipelineConfig, registries, source=None) -> Components:
    """Create every component of ``config`` from the registries.

    Parameters are validated against each component's registered model;
    errors are :class:`~lfcs.errors.ConfigError` naming ``source`` and the
    key path, unknown names :class:`~lfcs.errors.UnknownComponentError`.
    """
    def make(registry, comp: ComponentConfig, where: str) -> Component:
        spec = registry.get(comp.name, source=source)
        obj = registry.create(comp.name, comp.params, source=source, where=f"{where}.params")
        return Component(comp.name, registry.kind, spec.plugin or comp.name, obj)

    filters = [make(registries.scan_filters, f, f"filters[{i}]")
               for i, f in enumerate(config.filters)]
    return Components(filters=filters,
                      extractor=make(registries.extractors, config.extractor, "extractor"),
                      matcher=make(registries.matchers, config.matcher, "matcher"),
                      gate=make(registries.gates, config.gate, "gate"),
                      motion=make(registries.motion_models, config.motion, "motion"))


def make_log_reader(config: PipelineConfig, registries, log_path, source=None):
    """The log reader named in ``[log]``, or the one registered for the log's suffix."""
    regs = registries.log_readers
    name = config.log.reader or regs.for_file(log_path, hint="set [log] reader in the config").name
    return name, regs.create(name, config.log.params, source=source, where="log.params")


def open_log(config: PipelineConfig, registries, log_path, source=None):
    """The events of ``log_path``, streamed by the reader :func:`make_log_reader` picks,
    the reader's crashes named as its plugin's
    (:func:`~lfcs.components.guarded_events`)."""
    name, reader = make_log_reader(config, registries, log_path, source=source)
    plugin = registries.log_readers.get(name).plugin or name
    return guarded_events(reader.read(log_path), Component(name, "log reader", plugin, reader))
