"""Benchmark of ``lfcs audit``: cells per second.

* a synthetic 1,000-line office floor (11 x 11 rooms of 5 m, single-line walls
  with doors, 8 pillars), 40,000 cells, 360 degree sensor, 0.5 degree beams,
  10 m range -- target: <= 10 s on one core (``taskset -c 0``), i.e.
  >= 4,000 cells/s; then the same with a 270 degree sensor at 8 headings
  (the headings share each cell's visibility and beams), same target;
* the largest real plans (``barcelona-pavilion.dxf``: most lines,
  ``ceco-house.dxf``: largest floor), via the DXF reader and the conversion
  with the layer configs of ``docs/audit-layers/``, at 0.25 m cells, at
  0.3 m and 2.0 m;
* **scale** (issue 24): a small and a large generated multi-wing floor of
  the same kind (:func:`lfcs.simulation.floors.multiwing_floor`, 18 m deep
  wings of rooms on both sides of a corridor: 72 x 56 m with about 1,800
  lines, and 168 x 93 m with about 4,500 lines and two 57 m courtyards), the
  default audit at 0.5 m cells (360 degrees, 10 m range, 2 m height), side by
  side: cells/s of the per-cell work (``audit_cells``, all cells and the cells
  that see a line: a blind cell in a courtyard is cheap) and CPU of the whole
  audit (free space included); the ratio of the cells/s is the figure (1 =
  the cost of a cell does not depend on the plan).  The large floor also runs far from the
  origin (1.2e4 m, i.e. 1.2e7 mm) and, with ``--dask-workers N`` (a local
  Dask cluster of N processes on 127.0.0.1) or ``--scheduler ADDRESS``, with
  ``--jobs 2`` and on Dask: its wall time against one process is the speed-up.

Run: ``taskset -c 0 python benchmarks/bench_audit.py [--jobs N] [--fov DEG ...]
[--only scale] [--dask-workers N | --scheduler ADDRESS]`` (default ``--fov 360 270``).
Times are CPU seconds of this process (``--jobs 1``) and wall seconds; memory
is the process's peak resident set (``ru_maxrss``) after each case.
"""

from __future__ import annotations

import argparse
import resource
import time
from pathlib import Path

import numpy as np

from lfcs.audit import SensorModel, audit
from lfcs.audit.distribute import audit_cells
from lfcs.audit.freespace import free_space
from lfcs.linemap import LineMap
from lfcs.simulation.floors import multiwing_floor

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
    from lfcs.plugins.manager import load_registries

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


def peak_mb() -> float:
    """Peak resident set of this process so far, MB."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


SCALE_FLOORS = {"small": dict(width=72.0, height=56.0, depth=18.0),
                "large": dict(width=168.0, height=93.0, depth=18.0)}


def scale_case(name: str, origin=(0.0, 0.0)):
    """The default audit of a generated floor: per-cell cells/s and the whole audit's CPU."""
    floor = multiwing_floor(**SCALE_FLOORS[name], origin=origin)
    sensor = SensorModel()
    res, wall, cpu = timed(lambda: audit(floor, sensor, resolution=0.5))
    cells = res.cells
    _, _, free_cpu = timed(lambda: free_space(floor).cells(0.5))
    _, _, cell_cpu = timed(lambda: audit_cells(res.linemap, cells, sensor))
    seen = cells[res.klass != 0]
    _, _, seen_cpu = timed(lambda: audit_cells(res.linemap, seen, sensor))
    finite = bool(np.isfinite(res.results.posterior).all())
    print(f"{name} floor{' far from the origin' if any(origin) else ''}: {len(res.linemap)} "
          f"lines, {len(cells)} cells at 0.5 m: audit_cells {cell_cpu:.2f} s cpu -> "
          f"{len(cells) / cell_cpu:,.0f} cells/s ({len(seen) / seen_cpu:,.0f} cells/s on the "
          f"{len(seen)} that see a line); whole audit {cpu:.2f} s cpu "
          f"({cpu * 35_000 / len(cells):.2f} s per 35,000 cells; {wall:.2f} s wall; free space "
          f"and its cells {free_cpu:.2f} s); peak {peak_mb():.0f} MB; "
          f"observable {np.mean(res.klass == 2):.3f}; finite {finite}")
    return len(seen) / seen_cpu, floor, res


def dask_case(floor, cells, workers: int, scheduler: str | None):
    """Wall time of the large floor's cells on one process, ``--jobs 2`` and a Dask cluster."""
    sensor, plane = SensorModel(), floor.at_height(2.0)
    _, one, _ = timed(lambda: audit_cells(plane, cells, sensor))
    _, two, _ = timed(lambda: audit_cells(plane, cells, sensor, jobs=2))
    print(f"large floor with --jobs 2: {two:.2f} s wall against {one:.2f} s in one process -> "
          f"speed-up {one / two:.2f}")
    cluster = None
    if scheduler is None:  # a local cluster on the loopback only
        from distributed import LocalCluster

        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, host="127.0.0.1",
                               dashboard_address=None)
        scheduler = cluster.scheduler_address
    try:
        audit_cells(plane, cells[:2000], sensor, scheduler=scheduler)     # warm the workers
        _, dask_wall, _ = timed(lambda: audit_cells(plane, cells, sensor, scheduler=scheduler))
    finally:
        if cluster is not None:
            cluster.close()
    print(f"large floor on Dask ({scheduler}{f', {workers} local workers' if cluster else ''}): "
          f"{dask_wall:.2f} s wall against {one:.2f} s in one process -> "
          f"speed-up {one / dask_wall:.2f}")


def scale(args):
    audit(multiwing_floor(**SCALE_FLOORS["small"]), SensorModel(), resolution=2.0)  # warm-up
    small, _, _ = scale_case("small")
    large, floor, res = scale_case("large")
    print(f"cells/s (cells that see a line) large / small: {large / small:.2f} "
          f"(1 = independent of the plan's size)")
    scale_case("large", origin=(1.2e4, 1.2e4))
    if args.dask_workers or args.scheduler:
        dask_case(floor, res.cells, args.dask_workers, args.scheduler)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--fov", type=float, nargs="+", default=[360.0, 270.0])
    parser.add_argument("--only", choices=["scale"], help="run only these cases")
    parser.add_argument("--dask-workers", type=int, default=0,
                        help="run the large floor on a local Dask cluster of N processes")
    parser.add_argument("--scheduler", help="run the large floor on this Dask scheduler")
    args = parser.parse_args()
    if args.only is None:
        for fov in args.fov:
            synthetic(args.jobs, fov)
        for name in ("barcelona-pavilion", "ceco-house"):   # most lines / largest area
            real_plan(name, args.jobs, args.fov[0])
    scale(args)


if __name__ == "__main__":
    main()
