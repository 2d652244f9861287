"""Plan -> LineMap: clean-up, orientation and covariances, as a pure function.

:func:`plan_to_linemap` is what ``lfcs convert`` does after a plan reader
has produced a :class:`~lfcs.mapping.plan.Plan`: it checks the coordinates, cleans
the segments (:mod:`lfcs.mapping.cleanup`), orients every face
(:mod:`lfcs.mapping.orientation`) and gives each face the covariance of its
``(rho, alpha)`` from the as-built sigma of its segment
(:mod:`lfcs.mapping.map_covariance`).  It touches no file.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lfcs.errors import InputError
from lfcs.linemap import LineMap, label_array  # labels as str once per segment, not per face
from lfcs.mapping.cleanup import DEFAULT_MIN_LENGTH, DEFAULT_SNAP, CleanupReport, clean_plan
from lfcs.mapping.map_covariance import face_covariances
from lfcs.mapping.orientation import (DEFAULT_MAX_SOLID_AREA, DEFAULT_MAX_WALL_THICKNESS,
                                      OrientationReport, orient_plan)
from lfcs.mapping.plan import Plan
from lfcs.mapping.topology import category_codes

__all__ = ["ConversionReport", "plan_to_linemap", "check_finite"]


@dataclass(frozen=True)
class ConversionReport:
    """What a conversion did.

    Attributes
    ----------
    counts : dict
        The reader's counts (entities read per type, skipped, ...).
    units, units_source : str
        Source unit and where it came from.
    scale : float
        Metres per source unit.
    cleanup : CleanupReport
    orientation : OrientationReport
    lines : int
        Map lines written.
    extents : tuple of float
        ``(xmin, ymin, xmax, ymax)`` of the map, metres.
    layers : dict
        Layer -> map lines.
    """

    counts: dict
    units: str
    units_source: str
    scale: float
    cleanup: CleanupReport
    orientation: OrientationReport
    lines: int
    extents: tuple
    layers: dict = field(default_factory=dict)


def check_finite(plan: Plan) -> None:
    """Raise :class:`InputError` when a segment has a NaN or infinite coordinate."""
    bad = ~np.all(np.isfinite(plan.segments.reshape(len(plan), 4)), axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        handle = str(plan.handle[i]) if len(plan.handle) else ""
        where = f"entity {handle}" if handle else f"segment {i}"
        raise InputError(plan.source or None, f"{int(bad.sum())} segment(s) with NaN or infinite "
                                              f"coordinates (first: {where})")
    if not np.all(np.isfinite(plan.sigma)) or np.any(plan.sigma < 0):
        raise InputError(plan.source or None, "as-built sigma must be finite and >= 0")


def _lines_per_layer(segment_layer, parent) -> dict:
    """``{layer: lines}`` sorted by name, of lines from the segments ``parent`` (one per line).

    Counted on the segments' layer codes (no per-line string conversion); the
    names are ``str`` of the layers, as :class:`~lfcs.linemap.LineMap` stores them.
    """
    codes, k = category_codes(segment_layer)
    names = list(dict.fromkeys(np.asarray(segment_layer, dtype=object).ravel().tolist()))
    counts = {}
    for name, count in zip(names, np.bincount(codes[parent], minlength=k).tolist()):
        if count:
            counts[str(name)] = counts.get(str(name), 0) + count
    return dict(sorted(counts.items()))


def plan_to_linemap(plan: Plan, *, seeds=None, snap_tolerance: float = DEFAULT_SNAP,
                    min_length: float = DEFAULT_MIN_LENGTH,
                    max_wall_thickness: float = DEFAULT_MAX_WALL_THICKNESS,
                    max_solid_area: float = DEFAULT_MAX_SOLID_AREA):
    """Convert a plan (metres) into an oriented line map.

    Parameters
    ----------
    plan : Plan
    seeds : array_like, shape (S, 2), optional
        Free-space seed points (metres), in addition to ``plan.seeds``.
    snap_tolerance : float
        Endpoint snapping distance, metres.
    min_length : float
        Shortest segment kept, metres.
    max_wall_thickness, max_solid_area : float
        Solid-region limits of the orientation rule (metres, square metres).

    Returns
    -------
    linemap : LineMap
        One line per face; a wall drawn as a single line gives two
        (``two_sided``).  ``meta`` records source, units and rule counts.
    report : ConversionReport

    Raises
    ------
    InputError
        NaN/inf coordinates, an empty plan, or nothing left after clean-up.
    """
    check_finite(plan)
    source = plan.source or None
    if not len(plan):
        raise InputError(source, "the plan has no segments to convert")
    cleaned, cleanup = clean_plan(plan, snap_tolerance=snap_tolerance, min_length=min_length)
    if not len(cleaned):
        raise InputError(source, f"no segment is longer than {min_length} m after clean-up "
                                 f"(wrong units?)")
    faces, orientation = orient_plan(cleaned, seeds, max_wall_thickness=max_wall_thickness,
                                     max_solid_area=max_solid_area,
                                     node_tolerance=snap_tolerance)
    p = faces.parent
    linemap = LineMap.from_faces(
        faces.start, faces.end, faces.normal,
        covariance=face_covariances(faces.start, faces.end, faces.normal, cleaned.sigma[p]),
        z=faces.z, layer=label_array(cleaned.layer)[p], handle=label_array(cleaned.handle)[p],
        transparent=cleaned.transparent[p], two_sided=faces.two_sided,
        meta={"source": plan.source, "units": plan.units, "units_source": plan.units_source,
              "scale": float(plan.scale), "rules": dict(orientation.faces),
              **({"rooms": plan.rooms} if plan.rooms else {}),
              **({"labels": plan.labels} if plan.labels else {}),
              **({"doors": np.round(plan.doors, 4).tolist()} if len(plan.doors) else {})})
    per_layer = _lines_per_layer(cleaned.layer, p)
    report = ConversionReport(plan.counts, plan.units, plan.units_source, float(plan.scale),
                              cleanup, orientation, len(linemap), tuple(linemap.extents()),
                              per_layer)
    return linemap, report
