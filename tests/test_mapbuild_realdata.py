"""build-map on slices of the real ACES corrected log (Freiburg; data by P. Beeson):
a sparse corrected log and a corridor driven once keep their walls.

Support counted in scans and seconds (5 observations, 2 of them 5 s apart) kept
27 faces of the sparse slice (34 % of its scan points on the map) and 18 of the
corridor (60 %); counted in viewpoints, 80 (65 %) and 41 (73 %).
"""

import gzip

import numpy as np
import pytest

from conftest import run_cli, shared_file
from lfcs.io.logs.carmen import iter_carmen
from lfcs.io.maps.mapjson import read_map
from lfcs.localization.scan_coverage import scan_coverage
from lfcs.scans.scan import ScanEvent


def _scan_slice(src, dst, keep):
    """Copy the header and the FLASER lines whose index ``keep(k)`` accepts (ODOM dropped)."""
    k = 0
    with gzip.open(src, "rt") as fh, open(dst, "w") as out:
        for line in fh:
            word = line.split(maxsplit=1)[0] if line.strip() else ""
            if word == "FLASER":
                if keep(k):
                    out.write(line)
                k += 1
            elif word not in ("ODOM", "NEFF"):
                out.write(line)


def _coverage_of(log, built):
    scans = [e for e in iter_carmen(log) if isinstance(e, ScanEvent)]
    poses = np.array([e.odom_pose for e in scans])
    return scan_coverage([e.scan for e in scans], poses, built), len(scans)


@pytest.mark.realdata
@pytest.mark.slow
@pytest.mark.parametrize("name, keep, minimum", [
    # every 2nd of the first 200 corrected scans: one scan per 4.3 s, 135 m driven
    ("sparse", lambda k: k < 200 and k % 2 == 0, 0.5),
    # scans 100-159: 38 m along the southern corridor, driven once
    ("corridor", lambda k: 100 <= k < 160, 0.66),
])
def test_walls_of_a_sparse_or_once_driven_log_are_kept(tmp_path, name, keep, minimum):
    log = tmp_path / f"{name}.clf"
    _scan_slice(shared_file("logs/aces-corrected.clf.gz"), log, keep)
    res = run_cli("build-map", log, "-o", tmp_path / "m.json")
    assert res.code == 0, res
    built = read_map(tmp_path / "m.json")
    cov, n = _coverage_of(log, built)
    assert cov.overall > minimum, (name, len(built), cov.overall)
    assert built.meta["coverage"]["points"] == round(cov.overall, 4)
    assert built.meta["coverage"]["n_scans"] == n
    assert f"coverage: {100 * cov.overall:.1f} %" in res.out
