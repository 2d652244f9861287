"""The self-contained HTML of ``lfcs report``.

One file that needs no network to be read: the style sheet is inline, every
picture a ``data:`` PNG, no script at all, and a Content-Security-Policy
``<meta>`` forbids any load that is not a ``data:`` image (so even a file
edited afterwards cannot fetch anything).  Every string from the inputs
(paths, room names, commands, warnings) is HTML-escaped.  Printing (to PDF)
uses the ``@media print`` rules: no navigation, figures and table rows kept
whole.  :func:`render_report_html` keeps the file under the ``report_bytes``
limit (:mod:`lfcs.limits`) by drawing the pictures smaller.
"""

from __future__ import annotations

import base64
import hashlib
from html import escape

from lfcs.io.files.atomic import atomic_write_text
from lfcs.io.files.textfile import valid_text
from lfcs.limits import LimitError, limit

__all__ = ["STYLE", "content_security_policy", "report_html", "render_report_html",
           "write_report_html"]

STYLE = """
:root { --ink: #1b1f24; --muted: #57606a; --rule: #d0d7de; --band: #f6f8fa; }
* { box-sizing: border-box; }
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif;
       color: var(--ink); margin: 0 auto; max-width: 1100px; padding: 1.5em; }
h1 { font-size: 1.6em; margin: 0 0 .2em; } h2 { border-bottom: 2px solid var(--rule);
     padding-bottom: .2em; margin-top: 2em; } h3 { font-size: 1em; margin: 1.2em 0 .4em; }
.meta { color: var(--muted); font-size: .9em; }
code { font: .85em/1.3 ui-monospace, SFMono-Regular, Menlo, Consolas, monospace;
       overflow-wrap: anywhere; }
nav ol { columns: 2; margin: .5em 0; } nav a { color: #0550ae; text-decoration: none; }
figure { margin: 1em 0; } figure img { max-width: 100%; height: auto;
        border: 1px solid var(--rule); }
figcaption { color: var(--muted); font-size: .9em; }
table { border-collapse: collapse; margin: .5em 0 1em; font-size: .88em; width: 100%; }
caption { text-align: left; font-weight: 600; padding: .3em 0; }
th, td { border: 1px solid var(--rule); padding: .25em .5em; text-align: left;
         vertical-align: top; }
td.long { overflow-wrap: anywhere; font-size: .92em; }
th { background: var(--band); } tbody tr:nth-child(even) { background: #fbfcfd; }
.warn { background: #fff8c5; border-left: 4px solid #d4a72c; padding: .4em .8em; }
@media print {
  body { max-width: none; padding: 0; font-size: 10.5pt; }
  nav { display: none; }
  h2 { break-before: auto; break-after: avoid; }
  figure, tr, .warn { break-inside: avoid; }
  figure img { max-height: 16cm; width: auto; }
  a { color: inherit; text-decoration: none; }
  @page { size: A4; margin: 1.5cm; }
}
"""


def content_security_policy(style: str = STYLE) -> str:
    """The policy of the page: nothing but this style sheet and ``data:`` images."""
    digest = base64.b64encode(hashlib.sha256(style.encode("utf-8")).digest()).decode("ascii")
    return ("default-src 'none'; img-src data:; style-src 'sha256-" + digest + "'; "
            "script-src 'none'; object-src 'none'; base-uri 'none'; form-action 'none'")


def _cell(text: str) -> str:
    """One table cell; text with a long unbreakable word (a hash, a path) may wrap anywhere."""
    long = any(len(word) > 24 for word in text.split())
    return f'<td class="long">{escape(text)}</td>' if long else f"<td>{escape(text)}</td>"


def _table(table) -> str:
    head = "".join(f"<th>{escape(c)}</th>" for c in table.columns)
    body = "".join("<tr>" + "".join(_cell(str(v)) for v in row) + "</tr>" for row in table.rows)
    if not table.rows:
        body = f'<tr><td colspan="{len(table.columns)}">none</td></tr>'
    return (f"<table><caption>{escape(table.caption)}</caption><thead><tr>{head}</tr></thead>"
            f"<tbody>{body}</tbody></table>")


def _figure(number: int, spec, png: bytes) -> str:
    src = "data:image/png;base64," + base64.b64encode(png).decode("ascii")
    data = ", ".join(f"<code>{escape(i.path)}</code>" for i in spec.sources)
    return (f'<figure id="{escape(spec.key)}"><img src="{src}" alt="{escape(spec.caption)}">'
            f"<figcaption>Fig. {number}. {escape(spec.caption)} Data: {data}.</figcaption>"
            "</figure>")


def _section(section, images, first: int) -> str:
    parts = [f'<section id="{escape(section.key)}"><h2>{escape(section.title)}</h2>']
    for text in section.paragraphs:
        klass = ' class="warn"' if text.startswith("Warning") else ""
        parts.append(f"<p{klass}>{escape(text)}</p>")
    for k, spec in enumerate(section.figures):
        parts.append(_figure(first + k, spec, images[spec.key]))
    parts.extend(_table(t) for t in section.tables)
    parts.append("</section>")
    return "\n".join(parts)


def report_html(report, images: dict) -> str:
    """The HTML text of a :class:`~lfcs.report.model.DeploymentReport`.

    Parameters
    ----------
    report : DeploymentReport
    images : dict
        Figure key -> PNG bytes, for every figure of the report.
    """
    toc = "".join(f'<li><a href="#{escape(s.key)}">{escape(s.title)}</a></li>'
                  for s in report.sections)
    body, number = [], 1
    for section in report.sections:
        body.append(_section(section, images, number))
        number += len(section.figures)
    return "\n".join([
        "<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
        f'<meta http-equiv="Content-Security-Policy" content="{escape(content_security_policy())}">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        '<meta name="referrer" content="no-referrer">',
        f"<title>{escape(report.title)}</title>", f"<style>{STYLE}</style>", "</head>", "<body>",
        f"<header><h1>{escape(report.title)}</h1><p class=\"meta\">lfcs {escape(report.lfcs_version)}"
        f" &middot; <code>{escape(report.command)}</code></p></header>",
        f"<nav><ol>{toc}</ol></nav>", *body, "</body>", "</html>", ""])


def render_report_html(report, draw, *, dpi: float = 90.0, min_dpi: float = 30.0) -> str:
    """Draw every figure and write the HTML, smaller pictures until it fits ``report_bytes``.

    Parameters
    ----------
    report : DeploymentReport
    draw : callable
        ``draw(spec, dpi) -> PNG bytes``
        (:func:`lfcs.report.figures.figure_png`).
    dpi, min_dpi : float
        First and smallest resolution tried.

    Returns
    -------
    str
        The HTML; :class:`~lfcs.limits.LimitError` when even ``min_dpi`` is too large.
    """
    cap = limit("report_bytes")
    while True:
        images = {spec.key: draw(spec, dpi) for spec in report.figures}
        html = valid_text(report_html(report, images))  # an input's name: bytes not UTF-8
        size = len(html.encode("utf-8"))
        if size <= cap:
            return html
        pictures = sum(len(p) for p in images.values()) * 4 / 3
        text = size - pictures
        if dpi <= min_dpi or text >= cap:
            raise LimitError(None, "report_bytes", size, f"pictures at {dpi:.0f} dpi")
        room = max(cap - text, 1.0) / max(pictures, 1.0)
        dpi = max(min_dpi, dpi * min(0.9, 0.95 * room ** 0.5))


def write_report_html(path, html: str) -> None:
    """Write the HTML atomically (UTF-8)."""
    atomic_write_text(path, html)
