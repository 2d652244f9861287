"""Print the wall figures of the shared IFC models, storey by storey, at 0.3 / 1.0 / 2.0 m.

    python scripts/ifc_sections.py

Per storey and height (see lfcs.io.plans.ifc.check for the definitions): the plain
cut of the storey's walls summed wall by wall (the method and definition of
../shared/data/ifc/README.md's reference rows), the outline of the union of
those cuts (the faces that border free space), the map's wall faces, the
map's glass, and the extent of the map's wall faces.  This is the table of
docs/ifc.md.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lfcs.io.plans.ifc.check import wall_figures
from lfcs.io.plans.ifc.model import open_model
from lfcs.io.plans.ifc.reader import read_storey
from lfcs.mapping.plan import PlanReadOptions

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "ifc"
MODELS = (("FZK-Haus", "AC20-FZK-Haus.ifc"), ("Office", "Office_A_20110811.ifc"))
HEIGHTS = (0.3, 1.0, 2.0)


def rows():
    """``(model, storey, WallFigures, glass length)`` per storey and height."""
    for label, name in MODELS:
        for i, st in enumerate(open_model(DATA / name).storeys):
            cut = read_storey(DATA / name, PlanReadOptions(storey=str(i), heights=list(HEIGHTS)))
            plan = cut.plan
            for h in HEIGHTS:
                at = plan.select((plan.z[:, 0] <= h) & (h <= plan.z[:, 1]) & plan.transparent)
                glass = float(np.hypot(*(at.segments[:, 1] - at.segments[:, 0]).T).sum())
                yield label, st.name, wall_figures(cut, h), glass


def main() -> None:
    print("| model | storey | h (m) | wall cut, wall by wall (m) | outline of the union (m) "
          "| map wall faces (m) | map − outline | map glass (m) | map extent (m) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for label, storey, f, glass in rows():
        x0, y0, x1, y1 = f.map_extent
        print(f"| {label} | {storey} | {f.height:.1f} | {f.cut_length:.1f} | "
              f"{f.outline_length:.1f} | {f.map_length:.1f} | "
              f"{percent(f.map_length, f.outline_length)} | {glass:.1f} | "
              f"{x1 - x0:.2f} × {y1 - y0:.2f} |")


def percent(value: float, reference: float) -> str:
    """``value`` against ``reference`` as "−0.2 %" (one decimal, no "−0.0")."""
    p = round(100 * (value / reference - 1), 1) + 0.0
    return f"{p:+.1f} %".replace("-", "−") if p else "0.0 %"


if __name__ == "__main__":
    main()
