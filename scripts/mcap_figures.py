"""Draw docs/mcap-figures/ from MCAP recordings of the bundled walk, read back.

Converts ``maps/office.dxf``, runs ``lfcs run ... --mcap`` on ``maps/office-walk.jsonl.gz``
with its truth, and draws one moment of the recording from the file's messages
(:func:`lfcs.io.figures.recording.write_recording_png`).  Run from the repository root:
``python scripts/mcap_figures.py [--out docs/mcap-figures] [--scan 200]``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def lfcs(*args) -> None:
    proc = subprocess.run([sys.executable, "-m", "lfcs.cli.main", *map(str, args)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(proc.stderr)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "mcap-figures")
    parser.add_argument("--scan", type=int, default=200)
    args = parser.parse_args(argv)
    from lfcs.io.figures.recording import write_recording_png

    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        lfcs("convert", ROOT / "maps/office.dxf", "--layer-config",
             ROOT / "maps/office-layers.toml", "-o", d / "map.json")
        lfcs("run", "--map", d / "map.json", "--log", ROOT / "maps/office-walk.jsonl.gz",
             "--height", "2.0", "--config", ROOT / "maps/pipeline.toml", "--out", d / "walk.csv",
             "--mcap", d / "walk.mcap", "--truth", ROOT / "maps/office-walk-truth.csv", "-q")
        f = write_recording_png(args.out / "walk-frame.png", d / "walk.mcap", args.scan)
    print(f"wrote {args.out / 'walk-frame.png'} (t = {f['t']:.2f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
