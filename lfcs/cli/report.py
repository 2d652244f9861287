"""``lfcs report``: one self-contained HTML deployment report of an audit and of runs.

Reads an ``lfcs audit --json`` report (every compared height, rooms when the
plan has them), optionally ``lfcs evaluate --json`` reports, ``lfcs run
--out`` trajectories and ``lfcs signoff --json`` reports; assembles the report (:func:`lfcs.report.assemble.assemble_report`),
draws it (:mod:`lfcs.report.figures`) and writes one HTML file that
loads nothing from the network (:mod:`lfcs.report.html`).  Exit 2 with
one line naming the file on bad input, before anything is written.
"""

from __future__ import annotations

from pathlib import Path

import click

from lfcs.cli.options import command_line, quiet_option

__all__ = ["command"]

_FILE = click.Path(dir_okay=False, path_type=Path)


@click.command("report")
@click.option("--audit", "audit_path", type=_FILE, required=True, metavar="AUDIT.json",
              help="lfcs audit --json report (with --compare-heights: every height).")
@click.option("--evaluation", "evaluation_paths", type=_FILE, multiple=True,
              metavar="EVAL.json", help="lfcs evaluate --json report; repeatable.")
@click.option("--trajectory", "trajectory_paths", type=_FILE, multiple=True,
              metavar="TRAJ.csv", help="lfcs run --out trajectory; repeatable.")
@click.option("--signoff", "signoff_paths", type=_FILE, multiple=True, metavar="SIGNOFF.json",
              help="lfcs signoff --json report (error per height and crowd); repeatable.")
@click.option("-o", "--output", type=_FILE, required=True, metavar="OUT.html",
              help="The HTML report to write.")
@quiet_option
def command(audit_path, evaluation_paths, trajectory_paths, signoff_paths, output, quiet):
    """Write a self-contained HTML deployment report (no network needed to read it).

    Heatmaps per height, degenerate and blind zones, rooms, the best height
    and why, errors over time, the sign-offs per height and crowd, every figure with the command that produced
    it, the lfcs version and the inputs' SHA-256.  Prints to PDF.
    """
    from lfcs.io.files.outputs import OutputGuard

    inputs = {"evaluations": evaluation_paths, "trajectories": trajectory_paths,
              "signoffs": signoff_paths}
    guard = OutputGuard(inputs=[audit_path, *(p for v in inputs.values() for p in v)],
                        outputs={"-o": output}).check()
    html = _html(audit_path, inputs, output)
    from lfcs.report.html import write_report_html

    with guard.staged() as tmp:
        write_report_html(tmp[output], html)
    if not quiet:
        size = len(html.encode("utf-8"))
        click.echo(f"lfcs report: wrote {output} ({size / 1e6:.2f} MB)", err=True)
    return 0


def _html(audit_path, inputs: dict, output) -> str:
    """Read and check every input, then assemble and draw the report."""
    from lfcs import __version__
    from lfcs.errors import InputError
    from lfcs.report.assemble import assemble_report
    from lfcs.report.inputs import (read_audit_input, read_evaluation_input,
                                           read_signoff_input, read_trajectory_input)
    from lfcs.report.figures import figure_png
    from lfcs.report.html import render_report_html
    from lfcs.limits import LimitError

    for path in (audit_path, *(p for v in inputs.values() for p in v)):
        if not path.exists():
            raise InputError(path, "no such file")
    audit, audit_file = read_audit_input(audit_path)
    readers = {"evaluations": read_evaluation_input, "trajectories": read_trajectory_input,
               "signoffs": read_signoff_input}
    parts = {key: [readers[key](p)[::-1] for p in paths] for key, paths in inputs.items()}
    report = assemble_report(audit, audit_file, **parts, version=__version__,
                             command=command_line())
    try:
        return render_report_html(report, figure_png)
    except LimitError as exc:
        raise InputError(output, exc.problem) from None
