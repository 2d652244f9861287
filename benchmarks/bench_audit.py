"""Benchmark of ``lfcs audit``: cells per second.

* a synthetic 1,000-line office floor (11 x 11 rooms of 5 m, single-line walls
  with doors, 8 pillars), 40,000 cells, 360 degree sensor, 0.5 degree beams,
  10 m range -- target: <= 10 s on one core (``taskset -c 0``), i.e.
  >= 4,000 cells/s; then the same with a 270 degree sensor at 8 headings
  (the headings share each cell's visibility and beams), same target;
* the largest real plans (``barcelona-pavilion.dxf``: most lines,
  ``ceco-house.dxf``: largest floor), via the DXF reader and the conversion
  with the layer configs of ``docs/audit-layers/``, at 0.25 m cells, at
  0.3 m and 2.0 m.

Run: ``taskset -c 0 python benchmarks/bench_audit.py [--jobs N] [--fov DEG ...]``
(default ``--fov 360 270``).
Times are CPU seconds of this process (``--jobs 1``) and wall seconds.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from lfcs.audit import SensorModel, audit
from lfcs.audit.distribute import audit_cells
from lfcs.linemap import LineMap

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data"


def office_floor(rooms: int = 11, room: float = 5.0, door: float = 1.0, pillars: int = 8):
    """A grid of rooms with single-line walls (two faces each) and a door in every inner wall."""
    starts, ends = [], []

    def wall(p, q):
        starts.append(p)
        ends.append(q)

    for j in range(rooms + 1):
        for i in range(rooms):
            x0, y = i * room, j * room
            if 0 < j < rooms:
                m = x0 + room / 2
                wall((x0, y), (m - door / 2, y))
                wall((m + door / 2, y), (x0 + room, y))
            else:
                wall((x0, y), (x0 + room, y))
    for i in range(rooms + 1):
        for j in range(rooms):
            x, y0 = i * room, j * room
            if 0 < i < rooms:
                m = y0 + room / 2
                wall((x, y0), (x, m - door / 2))
                wall((x, m + door / 2), (x, y0 + room))
            else:
                wall((x, y0), (x, y0 + room))
    s, e = np.array(starts, float), np.array(ends, float)
    d = e - s
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(d[:, 0], d[:, 1])[:, None]
    walls = LineMap.from_faces(np.r_[s, e], np.r_[e, s], np.r_[n, -n],
                               two_sided=np.ones(2 * len(s), bool))
    parts = [walls]
    rng = np.random.default_rng(1)
    for cx, cy in rng.integers(0, rooms, (pillars, 2)) * room + room * 0.3:
        v = np.array([(cx, cy), (cx + 0.4, cy), (cx + 0.4, cy + 0.4), (cx, cy + 0.4)])
        q = np.roll(v, -1, axis=0)
        dd = q - v
        parts.append(LineMap.from_faces(v, q, -np.stack([-dd[:, 1], dd[:, 0]], 1) / 0.4))
    return LineMap.concatenate(parts)


def timed(fn):
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - wall, time.process_time() - cpu


def synthetic(jobs: int, fov: float):
    m = office_floor()
    side = 11 * 5.0
    g = (np.arange(200) + 0.5) * side / 200
    cells = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    sensor = SensorModel(height=1.0, max_range=10.0, fov_deg=fov,
                         headings=None if fov >= 360 else 8)
    res, wall, cpu = timed(lambda: audit_cells(m, cells, sensor, jobs=jobs))
    klass = np.bincount(res.klass.min(axis=1), minlength=3) / len(cells)
    t = cpu if jobs == 1 else wall
    print(f"synthetic: {len(m)} lines, {len(cells)} cells, fov {fov:g} deg, "
          f"{sensor.n_headings} heading(s), {sensor.beams_per_turn} beams/turn, jobs {jobs}: {wall:.2f} s wall, {cpu:.2f} s cpu "
          f"-> {len(cells) / t:,.0f} cells/s (target >= 4,000 cells/s on one core); "
          f"observable {klass[2]:.3f}")


def real_plan(name: str, jobs: int, fov: float):
    path = SHARED / "dxf" / f"{name}.dxf"
    if not path.exists():
        print(f"real plan: ../shared/data/dxf/{name}.dxf not available, skipped")
        return
    from lfcs.mapping.convert import plan_to_linemap
    from lfcs.mapping.layers import read_layer_config
    from lfcs.mapping.plan import PlanReadOptions
    from lfcs.plugins import load_registries

    readers = load_registries().plan_readers
    config = read_layer_config(ROOT / "docs" / "audit-layers" / f"{name}.toml")
    plan = readers.create("dxf").read(path, PlanReadOptions(layer_config=config))
    linemap, _ = plan_to_linemap(plan)
    for h in (0.3, 2.0):
        sensor = SensorModel(height=h, fov_deg=fov)
        res, wall, cpu = timed(lambda s=sensor: audit(linemap, s, resolution=0.25, door_gap=2.5,
                                                      jobs=jobs))
        t = cpu if jobs == 1 else wall
        s = res.report()["summary"]
        print(f"{name} at {h:g} m: {len(res.linemap)} lines, {s['cells']} cells at 0.25 m "
              f"(free space included): {wall:.2f} s wall, {cpu:.2f} s cpu -> "
              f"{s['cells'] / t:,.0f} cells/s; observable {s['observable_fraction']:.3f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--fov", type=float, nargs="+", default=[360.0, 270.0])
    args = parser.parse_args()
    for fov in args.fov:
        synthetic(args.jobs, fov)
    for name in ("barcelona-pavilion", "ceco-house"):   # most lines / largest area
        real_plan(name, args.jobs, args.fov[0])


if __name__ == "__main__":
    main()
