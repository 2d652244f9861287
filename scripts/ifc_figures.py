"""Draw docs/ifc-figures/: each storey of the FZK-Haus at 0.3 / 1.0 / 2.0 m (and 0.5 / 1.5 m).

    python scripts/ifc_figures.py [OUT_DIR]

Runs ``lfcs convert`` and ``lfcs render`` as docs/ifc.md shows them.  Only the
FZK-Haus is drawn: ../shared/data/ifc/README.md reports it offered for
unrestricted use with credit to IAI / KIT.  The office model has no licence
("do not redistribute plans made from it"), so no picture of it is written.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT.parent / "shared" / "data" / "ifc" / "AC20-FZK-Haus.ifc"
#: storey name -> heights drawn (metres above its floor)
STOREYS = {"Erdgeschoss": (0.3, 0.5, 1.0, 1.5, 2.0), "Dachgeschoss": (0.3, 1.0, 2.0)}
DPI = 70


def lfcs(*args) -> None:
    subprocess.run([sys.executable, "-m", "lfcs.cli.main", *map(str, args)], check=True)


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for storey, heights in STOREYS.items():
            lmap = Path(tmp) / f"haus-{storey.lower()}.json"
            lfcs("convert", MODEL, "--storey", storey, "--heights",
                 ",".join(f"{h:g}" for h in heights), "-o", lmap, "--quiet")
            for h in heights:
                lfcs("render", lmap, "--height", f"{h:g}", "--dpi", DPI,
                     "-o", out / f"haus-{storey.lower()}-{h:.1f}m.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "ifc-figures")
