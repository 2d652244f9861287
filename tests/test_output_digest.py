"""Every command's outputs on the bundled samples (and the shared data) are byte for byte
the pinned ones: a change meant to be behaviour-preserving (a move, a refactor) is.

``scripts/output_digest.py`` runs the README's commands; ``tests/data/output-digests.txt``
holds their digests for one platform (its first line).  A change that is meant to alter an
output regenerates the file (``python scripts/output_digest.py --pin``) in the same commit.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "output_digest.py"


def _script():
    spec = importlib.util.spec_from_file_location("output_digest", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_outputs_are_the_pinned_bytes():
    script = _script()
    pinned = script.PINNED.read_text().splitlines()
    if pinned[0] != script.fingerprint():
        pytest.skip(f"output digests were pinned on {pinned[0][2:]} and this is "
                    f"{script.fingerprint()[2:]}: float results may differ in the last bit "
                    "across platforms (regenerate with scripts/output_digest.py --pin)")
    proc = subprocess.run([sys.executable, str(SCRIPT)], cwd=ROOT, capture_output=True,
                          text=True, timeout=3600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    produced = proc.stdout.splitlines()
    assert produced, "the digest script ran no command"
    expected = [line for line in pinned[1:] if line]
    if script.SHARED.is_dir():
        assert produced == expected
    else:  # the shared-data commands are left out: the others must match
        assert [line for line in expected if line in produced] == produced
