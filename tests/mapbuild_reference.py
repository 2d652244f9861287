"""The straightforward face merge: every face against every kept face, scalar Python.

The reference :func:`lfcs.localization.mapbuild.merge.merge_faces` must agree
with (tests/test_mapbuild_merge.py; timed against it by
benchmarks/bench_mapbuild.py).  It is the merge ``lfcs build-map`` used before
the merge was indexed, with the kept face's extent extended by the merged
face's extent projected on the kept face's line.
"""

from __future__ import annotations

import numpy as np

from lfcs.geometry import angle_diff, project_on_line, signed_distance
from lfcs.localization.mapbuild.merge import face_points


def reference_merge_faces(face, f_rho, f_alpha, lo, hi, p) -> np.ndarray:
    """Same contract as :func:`lfcs.localization.mapbuild.merge.merge_faces`."""
    n = f_rho.shape[0]
    if n == 0:
        return face
    lo, hi = lo.copy(), hi.copy()
    counts = np.bincount(face, minlength=n)
    label = np.arange(n)
    kept: list[int] = []
    for j in np.argsort(-counts, kind="stable"):
        if counts[j] == 0:
            continue
        target, ends = -1, face_points(f_rho[j], f_alpha[j], lo[j], hi[j])
        for i in kept:
            if abs(float(angle_diff(f_alpha[i], f_alpha[j]))) > p.angle_tolerance:
                continue
            d = np.abs(signed_distance(ends, f_rho[i], f_alpha[i]))
            s = project_on_line(ends, f_rho[i], f_alpha[i])
            gap = max(s.min() - hi[i], lo[i] - s.max())
            if d.max() <= p.distance_tolerance and gap <= p.gap_tolerance:
                target = i
                break
        if target < 0:
            kept.append(int(j))
        else:
            label[j] = target
            lo[target], hi[target] = min(lo[target], s.min()), max(hi[target], s.max())
    return label[face]
