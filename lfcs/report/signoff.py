"""The "Sign-off: height × crowd" section of ``lfcs report``, from ``lfcs signoff --json`` reports.

:func:`signoff_section` is a pure function of the validated reports
(:class:`~lfcs.io.results.signoff_json.SignoffReport`) and their identities
(:class:`~lfcs.report.model.InputFile`): per report a paragraph of what was
simulated, the best height and why (the sign-off's own rule, with the
figures of the densest crowd that decided it), warnings for every row with
lost or off time, a table of every row and a figure (``kind="signoff"``:
mean position error against crowd density, one line per height).  Every
string is plain text (escaped when written).  Metres, degrees, seconds.
"""

from __future__ import annotations

from lfcs.report.model import FigureSpec, Section, Table, fmt

__all__ = ["SIGNOFF_COLUMNS", "signoff_section"]

#: The columns of a sign-off's table (one row per laser height and crowd).
SIGNOFF_COLUMNS = ("height", "people", "people per 100 m²", "runs", "scans",
                   "mean position error", "max position error", "mean heading error",
                   "max heading error", "lines matched per scan", "lost", "off")


def _rows(report) -> tuple:
    return tuple((f"{r.height_m:g} m", fmt(r.people), fmt(r.people_per_100m2, 3),
                  fmt(r.runs), fmt(r.scans), fmt(r.mean_position_m, 3, " m"),
                  fmt(r.max_position_m, 3, " m"), fmt(r.mean_heading_deg, 3, "°"),
                  fmt(r.max_heading_deg, 3, "°"), fmt(r.matched_per_scan, 3),
                  fmt(r.lost_s, 4, " s"), fmt(r.off_s, 4, " s")) for r in report.rows)


def _setup_text(report, path: str) -> str:
    s = report.setup
    return (f"{path}: map {s.map}; lasers at {', '.join(f'{h:g}' for h in s.heights_m)} m "
            f"({s.laser}); crowds of {', '.join(str(p) for p in s.people)} people; "
            f"{s.runs} walk(s) of {s.seconds:g} s per crowd (seeds {s.seed} to "
            f"{s.seed + s.runs - 1}, {s.route} route); {s.clutter_per_100m2:g} unmapped "
            f"boxes per 100 m²; a scan is off when its position error exceeds "
            f"{s.off_threshold_m:g} m.")


def _best_text(report) -> str:
    """The sign-off's best height and the densest crowd's figures that decided it."""
    if not report.rows:
        return "No best height: the sign-off has no rows."
    if report.best_height_m is None:
        return "No best height recorded in the file."
    densest = max(r.people for r in report.rows)
    rows = sorted((r for r in report.rows if r.people == densest), key=lambda r: r.height_m)
    best = next((r for r in rows if r.height_m == report.best_height_m), None)
    if best is None:
        return f"Best height: {report.best_height_m:g} m (as recorded in the file)."
    others = "; ".join(f"{r.height_m:g} m: off {fmt(r.off_s, 4, ' s')} "
                       f"({100 * r.off_fraction:.1f} %), mean error "
                       f"{fmt(r.mean_position_m, 3, ' m')}" for r in rows if r is not best)
    return (f"Best height: {best.height_m:g} m. In the densest crowd ({densest} people, "
            f"{fmt(best.people_per_100m2, 3)} per 100 m²) it was off by more than "
            f"{report.setup.off_threshold_m:g} m for {fmt(best.off_s, 4, ' s')} "
            f"({100 * best.off_fraction:.1f} % of its scans) with a mean position error of "
            f"{fmt(best.mean_position_m, 3, ' m')}" + (f" (other heights: {others})" if others
                                                       else "")
            + ". The rule: the least time off, then the smallest mean position error, in "
              "the densest crowd.")


def _warnings(report) -> list[str]:
    return [f"Warning: at {r.height_m:g} m with {r.people} people the filter was lost for "
            f"{fmt(r.lost_s, 4, ' s')} and off by more than {report.setup.off_threshold_m:g} m "
            f"for {fmt(r.off_s, 4, ' s')} ({100 * r.off_fraction:.1f} % of {r.scans} scans)."
            for r in report.rows if r.lost_s > 0 or r.off_s > 0]


def _figure(k: int, src, report) -> FigureSpec:
    heights = sorted({r.height_m for r in report.rows})
    lines = []
    for h in heights:
        rows = sorted((r for r in report.rows if r.height_m == h),
                      key=lambda r: (r.people_per_100m2, r.people))
        lines.append({"height": h, "density": [r.people_per_100m2 for r in rows],
                      "mean": [r.mean_position_m for r in rows],
                      "lost": [r.lost_s > 0 for r in rows], "off": [r.off_s > 0 for r in rows]})
    return FigureSpec(f"signoff-{k + 1}", "signoff",
                      f"Mean position error against crowd density, one line per laser height "
                      f"(rings: time off by more than {report.setup.off_threshold_m:g} m; "
                      f"crosses: time lost) ({src.path}).", src,
                      {"lines": lines, "threshold": report.setup.off_threshold_m})


def signoff_section(signoffs) -> Section | None:
    """The sign-off section of the report (``None`` without sign-offs).

    Parameters
    ----------
    signoffs : sequence of (InputFile, SignoffReport)

    Returns
    -------
    Section or None
    """
    if not signoffs:
        return None
    paragraphs, figures, tables = [("Crowded walks simulated with a laser at each height on "
                                    "the same robot, localized and scored against the truth "
                                    "(lfcs signoff): lost = the filter's own flag, off = "
                                    "position error above the threshold, in seconds over all "
                                    "runs.")], [], []
    for k, (src, report) in enumerate(signoffs):
        paragraphs += [_setup_text(report, src.path), _best_text(report), *_warnings(report)]
        if report.rows:
            figures.append(_figure(k, src, report))
        tables.append(Table(f"Sign-off per height and crowd (from {src.path})", SIGNOFF_COLUMNS,
                            _rows(report)))
    return Section("signoff", "Sign-off: height × crowd", tuple(paragraphs), tuple(figures),
                   tuple(tables))
