"""A fuzzer of the bad-input contract: valid seed files, mutated, fed to every command.

:func:`make_case` turns ``(seed, index)`` into one :class:`FuzzCase`: a valid
input of one format (plan as DXF or segments JSON, native map, layer config,
pipeline config, CARMEN / JSON-lines / scan-text log, reports read by
``lfcs report``), mutated (bytes flipped,
cut, numbers replaced by extreme values, JSON values replaced, tokens
inserted), a command that reads it and command-line options drawn from a
pool of valid and hostile values (``nan``, ``inf``, ``-1``, ``1e20``...), with
outputs sometimes aimed at an input or at a missing directory.
:func:`run_case` runs it in-process and returns the contract violations
(:func:`lfcs.testing.contract.contract_violations`).  ``scripts/fuzz.py``
runs many; ``tests/test_fuzz.py`` runs a few under hypothesis.
"""

from __future__ import annotations

import gzip
import json
import random
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfcs.testing.contract import HANG_GUARD_S, contract_violations, run_inprocess, snapshot

__all__ = ["FORMATS", "FuzzCase", "make_case", "run_case", "write_seed", "mutate_bytes",
           "replace_numbers"]

#: Values that option parsers and readers must survive.
HOSTILE = ["nan", "inf", "-inf", "-1", "0", "1e20", "1e308", "1e400", "5e-324", "x", "",
           "-0", "1e-9", "3", "0.5", "2.0", "NaN", "Infinity", "--", "10,", ",", "1,2,3"]
#: Replacement numbers inside files.
NUMBERS = ["nan", "NaN", "Infinity", "-Infinity", "inf", "1e308", "-1e308", "1e400", "5e-324",
           "0", "-0", "-1", "1e20", "1e-300", "123456789012345678901234567890", "0.0001",
           "\"1\"", "null", "true", "[]", "{}"]
TOKENS = [b"[", b"{", b"]]]]", b"\x00", b"\xff\xfe", b"nan", b"\n", b"\"", b"1e999",
          b"  0\nEOF\n", b"  0\nINSERT\n", b"#", b",", b"\r\n", b"\t"]

FORMATS = ("dxf", "segments", "map", "layers", "pipeline", "carmen", "jsonl", "jsonl.gz",
           "scantext", "bag", "audit", "trajectory", "signoff")
SUFFIX = {"dxf": ".dxf", "segments": ".json", "map": ".json", "layers": ".toml",
          "pipeline": ".toml", "carmen": ".clf", "jsonl": ".jsonl", "jsonl.gz": ".jsonl.gz",
          "scantext": ".scans.txt", "bag": "", "audit": ".json", "trajectory": ".csv",
          "signoff": ".json"}
#: Hostile LaserScan field values of bag messages.
BAG_FIELDS = {"ranges": [[], [float("nan")] * 181, [1e30] * 181, [-1.0] * 181, [2.0]],
              "angle_min": [float("nan"), float("inf"), -1e30], "angle_increment": [0.0, -0.01,
              float("nan"), 1e-30, 7.0], "range_min": [float("nan"), -5.0, 1e9],
              "range_max": [float("nan"), 0.0, -1.0, float("inf")],
              "time_increment": [float("nan"), -1.0, 1e9]}


@dataclass
class FuzzCase:
    """One generated invocation: ``args`` reads ``inputs`` and may write ``outputs``."""

    fmt: str
    mutation: str
    args: list
    inputs: list
    outputs: list = field(default_factory=list)


def _room_dxf(path: Path, rng: random.Random) -> None:
    import ezdxf

    doc = ezdxf.new("R2013")
    doc.header["$INSUNITS"] = rng.choice([4, 5, 6])
    scale = {4: 1000.0, 5: 100.0, 6: 1.0}[doc.header["$INSUNITS"]]
    w, h = rng.uniform(3, 12) * scale, rng.uniform(3, 9) * scale
    msp = doc.modelspace()
    pts = [(0, 0), (w, 0), (w, h), (0, h)]
    for a, b in zip(pts, pts[1:] + pts[:1]):
        msp.add_line(a, b, dxfattribs={"layer": "walls"})
    msp.add_circle((w / 2, h / 2), 0.2 * scale, dxfattribs={"layer": "columns"})
    msp.add_arc((0.3 * w, 0), 0.9 * scale, 0, 90, dxfattribs={"layer": "doors"})
    block = doc.blocks.new("DESK")
    block.add_lwpolyline([(0, 0), (1.2 * scale, 0), (1.2 * scale, 0.6 * scale)], close=True)
    msp.add_blockref("DESK", (0.6 * w, 0.6 * h), dxfattribs={"layer": "furniture"})
    doc.saveas(path)


def _scan_ranges(n: int = 181) -> np.ndarray:
    phi = np.linspace(-np.pi / 2, np.pi / 2, n)
    with np.errstate(divide="ignore"):
        walls = np.minimum.reduce([np.where(np.cos(phi - a) > 1e-9, r / np.cos(phi - a), np.inf)
                                   for r, a in ((2.5, -np.pi / 2), (3.0, 0.0), (2.0, np.pi / 2))])
    return np.minimum(walls, 30.0)


def _log_text(fmt: str, scans: int) -> str:
    r = _scan_ranges()
    rows = []
    for k in range(scans):
        t = 10.0 + 0.5 * k
        if fmt == "carmen":
            rows.append(f"ODOM {0.05 * k:.3f} 0 0 0 0 0 {t:.2f} host 0")
            rows.append(f"FLASER {len(r)} " + " ".join(f"{v:.3f}" for v in r)
                        + f" {0.05 * k:.3f} 0 0 {0.05 * k:.3f} 0 0 {t + 0.1:.2f} host 0")
        elif fmt.startswith("jsonl"):
            rows.append(json.dumps({"type": "odom", "t": t, "pose": [0.05 * k, 0.0, 0.0]}))
            rows.append(json.dumps({"type": "scan", "t": t + 0.1, "angle_min": -np.pi / 2,
                                    "angle_increment": np.pi / 180, "range_min": 0.02,
                                    "range_max": 30.0, "ranges": [round(v, 3) for v in r]}))
        else:
            rows.append(f"{t:.2f} {-np.pi / 2:.6f} {np.pi / 180:.6f} 0.02 30 {len(r)} "
                        + " ".join(f"{v:.3f}" for v in r))
    return "\n".join(rows) + "\n"


def _write_bag(path: Path, rng: random.Random, hostile: bool) -> str:
    """A ROS 2 bag of a few scans; ``hostile``: one message with hostile fields."""
    from lfcs.testing.bags import scan_bag

    scans = [{"ranges": _scan_ranges().tolist()} for _ in range(rng.randint(1, 3))]
    desc = "none"
    if hostile:
        key = rng.choice(sorted(BAG_FIELDS))
        scans[rng.randrange(len(scans))][key] = rng.choice(BAG_FIELDS[key])
        desc = f"bag-{key}"
    scan_bag(path, scans)
    return desc


def write_seed(fmt: str, path: Path, rng: random.Random) -> None:
    """A valid file of format ``fmt`` (one of :data:`FORMATS`) at ``path``."""
    if fmt == "bag":
        _write_bag(path, rng, hostile=False)
    elif fmt == "dxf":
        _room_dxf(path, rng)
    elif fmt == "segments":
        w, h = rng.uniform(3, 12), rng.uniform(3, 9)
        pts = [[0, 0], [w, 0], [w, h], [0, h]]
        segs = [{"start": a, "end": b, "layer": "walls", "faces": "left", "z": [0, 3]}
                for a, b in zip(pts, pts[1:] + pts[:1])]
        segs.append({"start": [1, 1], "end": [2, 1], "layer": "desk", "z": [0, 0.75]})
        path.write_text(json.dumps({"units": "m", "segments": segs}, indent=1))
    elif fmt == "map":
        from lfcs.io.maps.mapjson import write_map
        from lfcs.simulation import simple as sm

        write_map(sm.room_map(rng.uniform(3, 12), rng.uniform(3, 9), pillars=((2.0, 2.0, 0.5),)),
                  path)
    elif fmt == "audit":  # an lfcs audit report of a small room, two heights
        write_seed("map", path.with_name(path.stem + "-map.json"), rng)
        res = run_inprocess("audit", path.with_name(path.stem + "-map.json"), "--json", path,
                            "--resolution", "1.0", "--compare-heights", "0.5", "2.0", "-q")
        assert res.code == 0, res
    elif fmt == "trajectory":
        rows = ["t,x,y,theta,cov_xx,cov_xy,cov_xt,cov_yy,cov_yt,cov_tt,n_extracted,n_matched,"
                "nis,lost"] + [f"{0.2 * k},{0.1 * k},1.0,0.0,1e-4,0,0,1e-4,0,1e-5,5,3,1.2,0"
                               for k in range(rng.randint(1, 8))]
        path.write_text("\n".join(rows) + "\n")
    elif fmt == "signoff":
        _signoff_seed(path, rng)
    elif fmt == "layers":
        path.write_text('[defaults]\ninclude = true\nsigma = 0.02\n\n[[layer]]\npattern = "walls"'
                        '\nz = [0.0, 3.0]\n\n[[layer]]\npattern = "furniture"\nz = [0.0, 0.75]\n')
    elif fmt == "pipeline":
        path.write_text('[extractor]\nname = "split-and-merge"\n[extractor.params]\n'
                        'min_points = 6\nsplit_distance = 0.06\n[motion]\nname = "diff-drive"\n'
                        '[motion.params]\nalpha1 = 0.05\nalpha2 = 0.001\n[ekf]\n')
    else:
        text = _log_text(fmt, scans=rng.randint(1, 4))
        data = text.encode()
        path.write_bytes(gzip.compress(data, mtime=0) if fmt.endswith(".gz") else data)


def _signoff_seed(path: Path, rng: random.Random) -> None:
    """An lfcs signoff report of made-up rows (two heights, two crowds; no simulation)."""
    from lfcs.io.results.signoff_json import SignoffReport

    heights, people = [0.3, 2.0], [0, rng.randint(1, 20)]
    rows = [{"height_m": h, "people": p, "people_per_100m2": round(p * 2.5, 3), "runs": 1,
             "scans": 9, "mean_position_m": rng.uniform(0, 0.1), "max_position_m": 0.2,
             "mean_heading_deg": 0.5, "max_heading_deg": 2.0, "matched_per_scan": 4.0,
             "lost_s": 0.0, "lost_fraction": 0.0, "off_s": 0.25 * (h < 1), "off_fraction":
             round(1 / 9 * (h < 1), 5)} for h in heights for p in people]
    setup = {"map": "room.json", "heights_m": heights, "people": people, "runs": 1,
             "seconds": 2.0, "seed": 0, "clutter_per_100m2": 0.0, "off_threshold_m": 0.5,
             "laser": "180 deg", "route": "random"}
    report = SignoffReport(command=["lfcs", "signoff", "room.json"], lfcs_version="0",
                           setup=setup, rows=rows, best_height_m=2.0)
    path.write_text(json.dumps(report.model_dump(mode="json"), indent=1))


_NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _json_mutation(data, rng: random.Random):
    """Replace one value somewhere in parsed JSON by a hostile one."""
    path, node = [], data
    while isinstance(node, (dict, list)) and node and rng.random() < 0.8:
        key = rng.choice(list(node)) if isinstance(node, dict) else rng.randrange(len(node))
        path.append((node, key))
        node = node[key]
    if not path:
        return data
    parent, key = path[-1]
    choice = rng.random()
    if choice < 0.15 and isinstance(parent, dict):
        del parent[key]
    else:
        parent[key] = json.loads(rng.choice(["1e308", "-1", "0", "5e-324", "1e20", '"x"',
                                             "null", "[]", "{}", "[0, 0]", "true", '"nan"']))
    return data


def mutate_bytes(data: bytes, rng: random.Random, fmt: str) -> tuple[bytes, str]:
    """One random mutation of ``data``: ``(new bytes, description)``."""
    kind = rng.choice(["none", "flip", "cut", "number", "number", "token", "dup", "delete",
                       "json", "json"])
    if kind == "none" or not data:
        return data, "none"
    if fmt.endswith(".gz"):
        if rng.random() < 0.5:  # corrupt the compressed stream itself
            k = rng.randrange(len(data))
            return data[:k] + bytes([data[k] ^ rng.randrange(1, 256)]) + data[k + 1:], "gz-flip"
        inner, desc = mutate_bytes(gzip.decompress(data), rng, "jsonl")
        return gzip.compress(inner, mtime=0), desc
    k = rng.randrange(len(data))
    if kind == "flip":
        return data[:k] + bytes([data[k] ^ rng.randrange(1, 256)]) + data[k + 1:], "flip"
    if kind == "cut":
        return data[:k], "cut"
    if kind == "token":
        return data[:k] + rng.choice(TOKENS) * rng.choice([1, 1, 5, 3000]) + data[k:], "token"
    if kind == "dup":
        j = min(len(data), k + rng.randrange(1, 2000))
        return data[:j] + data[k:j] * rng.choice([2, 10]) + data[j:], "dup"
    if kind == "delete":
        return data[:k] + data[min(len(data), k + rng.randrange(1, 200)):], "delete"
    if kind == "json" and fmt in ("segments", "map", "audit", "signoff"):
        return json.dumps(_json_mutation(json.loads(data), rng)).encode(), "json"
    return replace_numbers(data, rng), "number"


def replace_numbers(data: bytes, rng: random.Random) -> bytes:
    """One to three numbers of ``data`` replaced by extreme values (:data:`NUMBERS`)."""
    numbers = list(_NUMBER.finditer(data))
    for m in rng.sample(numbers, min(len(numbers), rng.choice([1, 1, 3]))):
        data = data[:m.start()] + rng.choice(NUMBERS).encode() + data[m.end():]
        numbers = list(_NUMBER.finditer(data))  # offsets moved
        if not numbers:
            break
    return data


def _opt(rng: random.Random, valid: str) -> str:
    return valid if rng.random() < 0.85 else rng.choice(HOSTILE)


def _commands(fmt: str, src: Path, d: Path, rng: random.Random):
    """Candidate ``(args, outputs)`` for an input of format ``fmt``."""
    m, log = d / "room-map.json", d / "room.clf"
    o = d / "out"
    plan_like = [(["validate", src], []),
                 (["convert", src, "-o", o / "m.json", "--height", _opt(rng, "1.0")],
                  [o / "m.json"]),
                 (["audit", src, "--json", o / "a.json", "--resolution", _opt(rng, "0.5"),
                   "--max-range", _opt(rng, "8"), "--clearance", _opt(rng, "0.25"), "-q"],
                  [o / "a.json"]),
                 (["layers", src, "--json", o / "l.json", "--write-config", o / "l.toml",
                   "--units", _opt(rng, "m"), "-q"], [o / "l.json", o / "l.toml"])]
    logs = [(["extract", src, "--json", o / "l.json", "-q", "--limit", _opt(rng, "3")],
             [o / "l.json"]),
            (["extract", src, "--json", o / "l.json", "-q", "--png", o / "pics", "--png-every",
              _opt(rng, "1"), "--png-count", _opt(rng, "2")], [o / "l.json", o / "pics"]),
            (["unevenness", src, "--json", o / "u.json", "-q", "--window", _opt(rng, "16")],
             [o / "u.json"]),
            (["run", "--map", m, "--log", src, "--out", o / "t.csv", "-q"], [o / "t.csv"]),
            (["run", "--map", m, "--log", src, "--out", o / "t.csv", "--mcap", o / "t.mcap", "-q"],
             [o / "t.csv", o / "t.mcap"])]
    return {
        "dxf": plan_like, "segments": plan_like,
        "map": [(["validate", src], []),
                (["render", src, "-o", o / "r.png", "--dpi", _opt(rng, "40")], [o / "r.png"]),
                (["export-grid", src, "--height", _opt(rng, "1"), "--resolution",
                  _opt(rng, "0.1"), "--margin", _opt(rng, "1"), "-o", o / "g.yaml", "-q"],
                 [o / "g.yaml", o / "g.pgm"]),
                (["audit", src, "--json", o / "a.json", "--resolution", _opt(rng, "0.5"),
                  "--door-gap", _opt(rng, "1.2"), "--min-angle", _opt(rng, "15"), "-q",
                  "--geojson", o / "z.geojson", "--png", o / "h.png", "--compare-heights",
                  _opt(rng, "0.5"), _opt(rng, "2.0")],
                 [o / "a.json", o / "z.geojson", o / "h.png"]),
                (["run", "--map", src, "--log", log, "--out", o / "t.csv", "-q"],
                 [o / "t.csv"])],
        "layers": [(["validate", src], []),
                   (["convert", d / "room.dxf", "--layer-config", src, "-o", o / "m.json", "-q"],
                    [o / "m.json"])],
        "pipeline": [(["run", "--map", m, "--log", log, "--config", src, "--out", o / "t.csv",
                       "-q"], [o / "t.csv"])],
        "audit": [(["report", "--audit", src, "-o", o / "r.html", "-q"], [o / "r.html"])],
        "trajectory": [(["report", "--audit", d / "room-audit.json", "--trajectory", src, "-o",
                         o / "r.html", "-q"], [o / "r.html"])],
        "signoff": [(["report", "--audit", d / "room-audit.json", "--signoff", src, "-o",
                      o / "r.html", "-q"], [o / "r.html"])],
    }.get(fmt, logs)


def _aim_outputs(args: list, outputs: list, src: Path, d: Path, rng: random.Random):
    """Sometimes point an output at the input, a link to it, or a missing directory."""
    if not outputs or rng.random() > 0.15:
        return args, outputs
    target = outputs[0]
    how = rng.choice(["input", "symlink", "missing", "dir"])
    if how == "input":
        new = src
    elif how == "symlink":
        new = d / "out" / f"link{target.suffix}"
        if not new.is_symlink():
            new.symlink_to(src)
    elif how == "missing":
        new = d / "no-such-dir" / target.name
    else:
        new = d / "out"
    return [new if a == target else a for a in args], [new if o == target else o
                                                       for o in outputs]


def make_case(seed: int, index: int, workdir: Path) -> FuzzCase:
    """Case ``index`` of run ``seed``: files written under ``workdir`` (emptied first)."""
    import shutil

    rng = random.Random(f"{seed}:{index}")
    d = Path(workdir)
    shutil.rmtree(d, ignore_errors=True)
    (d / "out").mkdir(parents=True)
    fixed = random.Random(0)
    write_seed("map", d / "room-map.json", fixed)
    write_seed("carmen", d / "room.clf", fixed)
    write_seed("dxf", d / "room.dxf", fixed)
    fmt = rng.choice(FORMATS)
    src = d / f"input{SUFFIX[fmt]}"
    if fmt == "bag":
        mutation = _write_bag(src, rng, hostile=rng.random() < 0.7)
        if rng.random() < 0.2:  # or damage the storage file itself
            db = next(p for p in src.iterdir() if p.suffix in (".db3", ".mcap"))
            data, mutation = mutate_bytes(db.read_bytes(), rng, "bag")
            db.write_bytes(data)
    else:
        write_seed(fmt, src, rng)
        data, mutation = mutate_bytes(src.read_bytes(), rng, fmt)
        src.write_bytes(data)
    if fmt in ("trajectory", "signoff"):
        write_seed("audit", d / "room-audit.json", fixed)
    args, outputs = rng.choice(_commands(fmt, src, d, rng))
    args, outputs = _aim_outputs(list(args), list(outputs), src, d, rng)
    inputs = [src, d / "room-map.json", d / "room.clf", d / "room.dxf"]
    inputs += [p for p in (d / "room-audit.json",) if p.exists()]
    return FuzzCase(fmt, mutation, [str(a) for a in args], inputs, outputs)


def run_case(case: FuzzCase, *, max_seconds: float | None = None,
             hang_guard: float | None = HANG_GUARD_S):
    """Run ``case``; returns ``(outcome, violations)``.  ``max_seconds``: a CPU bound the
    long run reports slow cases by (the tests give none); ``hang_guard``: see
    :data:`lfcs.testing.contract.HANG_GUARD_S`."""
    import os

    before = snapshot(case.inputs)
    fresh = [o for o in case.outputs if not os.path.lexists(o)]  # aimed at existing files: not ours
    outcome = run_inprocess(*case.args, hang_guard=hang_guard)
    return outcome, contract_violations(outcome, before, fresh, max_seconds=max_seconds)
