"""Draw docs/plans-gallery/: the real plans' written configs, maps and audits.

    python scripts/plans_gallery.py [PLAN ...]

For each real plan of ``../shared/data/dxf`` (third-party: only the pictures and the
configs go into the repository, never the plans), the commands docs/plans-gallery.md
shows:

1. ``lfcs layers PLAN --write-config docs/plans-gallery/PLAN.written.toml``;
2. the map of the edited config ``docs/plans-gallery/PLAN.toml`` drawn at 0.3 and 2.0 m
   (``PLAN-0.3.png``, ``PLAN-2.0.png``);
3. the audit of the plan with the config **as written** (``--compare-heights 0.3 2.0``,
   the defaults otherwise: 0.25 m cells, 0.25 m clearance, the inside), its 2.0 m
   heatmap shrunk to ``PLAN-audit-2.0.png`` and its figures printed as the row of the
   gallery's audit table.

The house's written config keeps its site layers (6,500 plant lines): its audit takes
about 6 minutes on the shared 2-core machine; the other two about 10 s each.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "dxf"
OUT = ROOT / "docs" / "plans-gallery"
PLANS = ("ceco-house", "barcelona-pavilion", "hal9k-hackerspace")
HEIGHTS = (0.3, 2.0)
DPI = 60
#: The audit heatmap is shrunk by this factor and cut to a palette (the gallery keeps its
#: pictures under 40 kB).
SHRINK, COLOURS = 2, 32


def lfcs(*args) -> None:
    subprocess.run([sys.executable, "-m", "lfcs.cli.main", *map(str, args)], check=True,
                   cwd=ROOT)


def shrink(src: Path, dst: Path) -> None:
    from PIL import Image

    with Image.open(src) as im:
        im = im.convert("RGB")
        im = im.resize((im.width // SHRINK, im.height // SHRINK), Image.LANCZOS)
        im.quantize(COLOURS).save(dst, optimize=True)


def _pct(fraction: float) -> str:
    """One decimal, '100 %' and '0 %' for exact ends (the tables' style)."""
    if fraction in (0.0, 1.0):
        return f"{round(100 * fraction)} %"
    return f"{100 * fraction:.1f} %"


def audit_row(name: str, report: dict) -> str:
    """The gallery's audit table row of a report (docs/plans-gallery.md)."""
    s = report["summary"]
    by_h = {h["height"]: h for h in report["comparison"]["heights"]}
    low, high = by_h[0.3], by_h[2.0]
    outdoor = f"{s['outdoor_area_m2']:.2f} m²" if s["outdoor_area_m2"] else "0 m²"
    return (f"| {name} | {s['cells']:,} | {s['audited_area_m2']:.2f} m² | "
            f"{_pct(s['coverage'])} | {outdoor} | "
            f"{low['lines_at_height']} / {high['lines_at_height']} | "
            f"{_pct(low['observable_fraction'])} / {_pct(high['observable_fraction'])} | "
            f"{_pct(high['degenerate_fraction'])} |")


def main(names) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name in names:
            plan = DATA / f"{name}.dxf"
            written = OUT / f"{name}.written.toml"
            lfcs("layers", plan, "--write-config", written)
            lfcs("convert", plan, "--layer-config", OUT / f"{name}.toml", "-o",
                 tmp / f"{name}.json", "-q")
            for h in HEIGHTS:
                lfcs("render", tmp / f"{name}.json", "--height", f"{h:.1f}", "--dpi", DPI,
                     "--no-normals", "-o", OUT / f"{name}-{h:.1f}.png")
            report = tmp / f"{name}.audit.json"
            lfcs("audit", plan, "--layer-config", written, "--compare-heights",
                 *(f"{h:g}" for h in HEIGHTS), "--json", report, "--png",
                 tmp / f"{name}.png", "-q")
            shrink(tmp / f"{name}.2m.png", OUT / f"{name}-audit-2.0.png")
            print(audit_row(name, json.loads(report.read_text())), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:] or PLANS)
