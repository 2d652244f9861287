"""Print the wall sections of the shared IFC models beside the map the reader makes.

    python scripts/ifc_sections.py

Per storey and height: the plain triangle cut of the storey's walls (the
method of ../shared/data/ifc/README.md, for comparison with its reference
rows), then the map faces at that height (opaque and transparent length,
extent) after coincident faces are removed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lfcs.io.ifc.model import open_model
from lfcs.io.ifc.reader import mesh_elements, read_ifc_plan
from lfcs.mapping.mesh_section import section_triangles
from lfcs.mapping.plan import PlanReadOptions

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "ifc"
HEIGHTS = (0.3, 1.0, 2.0)


def _length(seg) -> float:
    return float(np.hypot(*(seg[:, 1] - seg[:, 0]).T).sum()) if len(seg) else 0.0


def main() -> None:
    print("model | storey | h m | wall cut m (README method) | map opaque m | map glass m | "
          "map faces | extent m")
    for name in ("AC20-FZK-Haus.ifc", "Office_A_20110811.ifc"):
        model = open_model(DATA / name)
        for i, st in enumerate(model.storeys):
            walls = mesh_elements([e for e in model.elements(st) if e.is_a("IfcWall")])
            plan = read_ifc_plan(DATA / name, PlanReadOptions(storey=str(i),
                                                              heights=list(HEIGHTS)))
            for h in HEIGHTS:
                raw = [section_triangles(tri, st.elevation + h)[0] for _, tri in walls]
                raw = np.concatenate(raw) if raw else np.zeros((0, 2, 2))
                at = plan.select((plan.z[:, 0] <= h) & (h <= plan.z[:, 1]))
                pts = at.segments.reshape(-1, 2)
                ext = (f"{np.ptp(pts[:, 0]):.2f} x {np.ptp(pts[:, 1]):.2f}" if len(pts)
                       else "-")
                print(f"{name} | {st.name} | {h:g} | {_length(raw):.1f} ({len(raw)} segs) | "
                      f"{_length(at.segments[~at.transparent]):.1f} | "
                      f"{_length(at.segments[at.transparent]):.1f} | {len(at)} | {ext}")


if __name__ == "__main__":
    main()
