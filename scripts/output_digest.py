"""Digest of every command's outputs on the bundled samples and the shared data.

Runs the README's commands into a temporary folder and prints one line per
output file: ``sha256  command-label/file``.  Run it before and after a
change that must not alter behaviour and compare the two listings::

    python scripts/output_digest.py > before.txt
    ... change ...
    python scripts/output_digest.py > after.txt && diff before.txt after.txt

Commands that use ``../shared/data`` are left out (with a note on stderr)
when that folder is absent.  ``tests/data/output-digests.txt`` pins the listing
(``tests/test_output_digest.py``): after a change that is *meant* to alter an
output, regenerate it with ``python scripts/output_digest.py --pin`` and say so
in the commit.  Its first line is the platform fingerprint the digests hold for
(float results may differ in the last bit elsewhere; the test skips there).  PNG/SVG pictures are not digested (matplotlib
embeds its version); none are made here.
"""

from __future__ import annotations

import hashlib
import os
import platform
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared" / "data"

#: (label, argv after "lfcs", needs shared data)
COMMANDS = [
    ("convert-office", ["convert", "maps/office.dxf", "--layer-config", "maps/office-layers.toml",
                        "-o", "{out}/map.json"], False),
    ("convert-segments", ["convert", "maps/office-segments.json", "-o", "{out}/seg.json"], False),
    ("layers-l-office", ["layers", "maps/l-office.dxf", "--json", "{out}/layers.json",
                         "--write-config", "{out}/layers.toml"], False),
    ("export-grid", ["export-grid", "{first}/map.json", "--height", "2.0", "--resolution", "0.05",
                     "-o", "{out}/grid.yaml"], False),
    ("audit-office", ["audit", "{first}/map.json", "--compare-heights", "0.3", "2.0",
                      "--json", "{out}/audit.json", "--geojson", "{out}/zones.geojson"], False),
    ("run-walk", ["run", "--map", "{first}/map.json", "--log", "maps/office-walk.jsonl.gz",
                  "--height", "2.0", "--config", "maps/pipeline.toml", "--out", "{out}/walk.csv"],
     False),
    ("extract-walk", ["extract", "maps/office-walk.jsonl.gz", "--json", "{out}/lines.json"], False),
    ("unevenness-walk", ["unevenness", "maps/office-walk.jsonl.gz", "--json", "{out}/u.json"],
     False),
    ("paper", ["paper", "correcting-power", "--json", "{out}/tables.json", "--samples", "21"],
     False),
    ("convert-pavilion", ["convert", "{shared}/dxf/barcelona-pavilion.dxf", "--layers",
                          "Walls,Columns,Crystal,Doors", "-o", "{out}/pavilion.json"], True),
    ("convert-ceco", ["convert", "{shared}/dxf/ceco-house.dxf", "-o", "{out}/ceco.json"], True),
    ("convert-hal9k", ["convert", "{shared}/dxf/hal9k-hackerspace.dxf", "-o", "{out}/hal9k.json"],
     True),
    ("audit-hal9k", ["audit", "{shared}/dxf/hal9k-hackerspace.dxf", "--layer-config",
                     "docs/audit-layers/hal9k-hackerspace.toml", "--compare-heights", "0.3", "2.0",
                     "--json", "{out}/hal9k-audit.json"], True),
    ("extract-intel", ["extract", "{shared}/logs/intel.clf.gz", "--json", "{out}/intel.json",
                       "--limit", "500"], True),
    ("unevenness-people", ["unevenness", "{shared}/scans/leg-tracker-people.scans.txt.gz",
                           "--json", "{out}/people.json"], True),
]


PINNED = ROOT / "tests" / "data" / "output-digests.txt"


def fingerprint() -> str:
    """The platform the digests hold for: machine, Python, numpy and numba versions."""
    import numba
    import numpy

    return (f"# {platform.machine()} python {platform.python_version()} numpy {numpy.__version__}"
            f" numba {numba.__version__}")


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def main() -> int:
    lines, failed = [], 0
    # a fixed folder: outputs such as the audit report name their input's path
    tmp = Path(tempfile.gettempdir()) / "lfcs-output-digest"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    try:
        first = None
        for label, argv, needs_shared in COMMANDS:
            if needs_shared and not SHARED.is_dir():
                print(f"skipped {label}: {SHARED} absent", file=sys.stderr)
                continue
            out = Path(tmp) / label
            out.mkdir()
            first = first or out
            # the shared data by its path relative to the repo: outputs record their input's
            # path, and a clone elsewhere must give the same bytes
            shared = os.path.relpath(SHARED, ROOT)
            args = [a.format(out=out, first=first, shared=shared) for a in argv]
            proc = subprocess.run([sys.executable, "-m", "lfcs.cli.main", *args], cwd=ROOT,
                                  capture_output=True, text=True)
            lines.append(f"exit {proc.returncode}  {label}")
            failed += proc.returncode != 0
            for f in sorted(out.iterdir()):
                shown = _digest(f)
                lines.append(f"{shown}  {label}/{f.name}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if "--pin" in sys.argv[1:]:
        PINNED.write_text(fingerprint() + "\n" + "\n".join(lines) + "\n")
    else:
        print("\n".join(lines))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
