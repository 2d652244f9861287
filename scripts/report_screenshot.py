"""The pictures of ``docs/report.md``: the bundled office's report, in headless Chromium.

    python scripts/report_screenshot.py [OUT_DIR]

Runs the README tour (convert the office, audit it at 0.3 and 2.0 m, localize
and evaluate the walk, a short sign-off at both heights in three crowds),
writes ``lfcs report`` of it in a temporary folder, opens it with
:func:`lfcs.testing.browser.render_page` (system Chromium, no network) and
saves the top of the page, the runs section and the sign-off section,
downscaled, to ``docs/report-figures/`` (or OUT_DIR).  Prints the report's size.
"""

from __future__ import annotations

import io
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAPS = ROOT / "maps"


def _lfcs(cwd: Path, *args) -> None:
    subprocess.run([sys.executable, "-m", "lfcs.cli.main", *map(str, args)], check=True,
                   stdout=subprocess.DEVNULL, cwd=cwd)


def _tour(d: Path) -> Path:
    """The README tour's commands in ``d``; returns the report."""
    _lfcs(d, "convert", MAPS / "office.dxf", "--layer-config", MAPS / "office-layers.toml",
          "-o", "map.json")
    _lfcs(d, "audit", "map.json", "--compare-heights", "0.3", "2.0", "--json", "audit.json", "-q")
    _lfcs(d, "run", "--map", "map.json", "--log", MAPS / "office-walk.jsonl.gz", "--height",
          "2.0", "--config", MAPS / "pipeline.toml", "--out", "walk.csv")
    _lfcs(d, "evaluate", "walk.csv", "--truth", MAPS / "office-walk-truth.csv", "--json",
          "eval.json")
    _lfcs(d, "signoff", "map.json", "--heights", "0.3,2.0", "--people", "0,10,30", "--seconds",
          "20", "--runs", "1", "--clutter", "4", "--json", "signoff.json", "-q")
    _lfcs(d, "report", "--audit", "audit.json", "--evaluation", "eval.json", "--trajectory",
          "walk.csv", "--signoff", "signoff.json", "-o", "office-report.html")
    return d / "office-report.html"


def _save(png: bytes, path: Path, *, height: int | None = None, width: int = 800) -> None:
    """A screenshot, cut to ``height`` CSS pixels, downscaled and palettized (small PNG)."""
    from PIL import Image

    image = Image.open(io.BytesIO(png))
    if height is not None:
        image = image.crop((0, 0, image.size[0], min(height, image.size[1])))
    image = image.resize((width, round(image.size[1] * width / image.size[0])), Image.LANCZOS)
    image.convert("RGB").quantize(colors=128).save(path, optimize=True)
    print(f"wrote {path}")


def main(out_dir: Path) -> None:
    from lfcs.testing.browser import find_chromium, render_page

    if find_chromium() is None:
        raise SystemExit("no Chromium found (apt-get install chromium, or set LFCS_CHROMIUM)")
    with tempfile.TemporaryDirectory() as tmp:
        html = _tour(Path(tmp))
        print(f"report: {html.stat().st_size / 1e6:.2f} MB")
        page = render_page(html, full_page=True, elements=("#runs", "#signoff"))
    out_dir.mkdir(parents=True, exist_ok=True)
    _save(page.screenshot, out_dir / "office-report-top.png", height=1450)
    _save(page.elements["#runs"], out_dir / "office-report-runs.png")
    _save(page.elements["#signoff"], out_dir / "office-report-signoff.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "report-figures")
