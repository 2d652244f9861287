"""Byte-level fuzzing of every text reader: invalid UTF-8, NUL bytes, binary garbage, cuts.

:func:`make_byte_case` turns ``(seed, index)`` into one
:class:`~lfcs.testing.fuzz.FuzzCase`: a valid text input of one kind
(:data:`TEXT_KINDS`: trajectory and truth CSVs, relations, CARMEN, JSON lines
plain and gzipped, scan text plain and gzipped, native map, segments JSON,
layer and pipeline configs, GeoJSON area, the reports ``lfcs report`` reads,
DXF), damaged at the byte level by :func:`mutate_text` (an invalid UTF-8
sequence, a byte >= 0x80, NUL bytes, a run of random bytes, the whole file
replaced by random bytes, a cut inside a multi-byte character, numbers
replaced by extreme values as :func:`lfcs.testing.fuzz.replace_numbers`; for
gzipped inputs also a flipped, cut, re-headed or extended compressed stream)
and given to one of the commands that read it (one in ten with output file
names holding a byte that is not UTF-8).  The other inputs of the
command are valid files written once per work directory (:func:`write_base`).  Run it with
:func:`lfcs.testing.fuzz.run_case`; ``scripts/fuzz.py --bytes`` runs many.
"""

from __future__ import annotations

import gzip
import json
import os
import random
import shutil
from pathlib import Path

import numpy as np

from lfcs.testing.fuzz import FuzzCase, replace_numbers, write_seed

__all__ = ["TEXT_KINDS", "BAD_UTF8", "mutate_text", "write_base", "make_byte_case"]

#: Byte sequences no UTF-8 decoder accepts (lone continuation, overlong, surrogate, > U+10FFFF,
#: a Latin-1 e-acute, a truncated three-byte sequence).
BAD_UTF8 = [b"\xff", b"\xfe", b"\x8a", b"\xc0\xaf", b"\xed\xa0\x80", b"\xf5\x80\x80\x80",
            b"\xe9", b"\xe2\x82"]
MUTATIONS = ("utf8", "utf8", "high-byte", "nul", "binary", "garbage", "cut-char", "number")
GZ_MUTATIONS = ("gz-flip", "gz-cut", "gz-header", "gz-trailing")

#: kind -> file name of the damaged input
TEXT_KINDS = {"trajectory": "input.csv", "truth": "input-truth.csv",
              "relations": "input.relations", "carmen": "input.clf", "jsonl": "input.jsonl",
              "jsonl.gz": "input.jsonl.gz", "scantext": "input.scans.txt",
              "scantext.gz": "input.scans.txt.gz", "map": "input.json",
              "segments": "input.json", "layers": "input.toml", "pipeline": "input.toml",
              "area": "input.geojson", "audit": "input.json", "evaluation": "input.json",
              "dxf": "input.dxf"}


def mutate_text(data: bytes, rng: random.Random, gzipped: bool = False) -> tuple[bytes, str]:
    """One byte-level damage of ``data``: ``(new bytes, description)``."""
    if gzipped:
        if rng.random() < 0.4:
            return _damage_stream(data, rng)
        inner, desc = mutate_text(gzip.decompress(data), rng)
        return gzip.compress(inner, mtime=0), "gz+" + desc
    kind = rng.choice(MUTATIONS)
    k = rng.randrange(len(data) + 1)
    if kind == "utf8":
        return data[:k] + rng.choice(BAD_UTF8) + data[k:], kind
    if kind == "high-byte":
        return data[:k] + bytes([rng.randrange(0x80, 0x100)]) + data[k + 1:], kind
    if kind == "nul":
        return data[:k] + b"\x00" * rng.choice([1, 1, 4, 100]) + data[k:], kind
    if kind == "binary":
        n = rng.choice([1, 8, 64, 1000])
        return data[:k] + rng.randbytes(n) + data[k + n:], kind
    if kind == "garbage":
        return rng.randbytes(rng.choice([1, 2, 100, 5000])), kind
    if kind == "number":  # not a byte damage: the values a text reader must check
        return replace_numbers(data, rng), kind
    char = rng.choice(["\u00e9", "\u2192", "\U0001f600"]).encode()  # cut inside a character
    return data[:k] + char[:rng.randrange(1, len(char))], kind


def _damage_stream(data: bytes, rng: random.Random) -> tuple[bytes, str]:
    kind = rng.choice(GZ_MUTATIONS)
    k = rng.randrange(2, len(data))
    if kind == "gz-flip":
        return data[:k] + bytes([data[k] ^ rng.randrange(1, 256)]) + data[k + 1:], kind
    if kind == "gz-cut":
        return data[:k], kind
    if kind == "gz-header":
        return data[:2] + rng.randbytes(8) + data[10:], kind
    return data + rng.randbytes(rng.choice([1, 20, 300])), kind


def _walk(base: Path) -> None:
    """A 6 s walk in the room: the JSON-lines, CARMEN and scan-text logs of its 30 scans,
    its truth CSV, a trajectory CSV (the truth, slightly off) and relations."""
    from lfcs.io.logs.jsonl_log import write_jsonl_log
    from lfcs.io.maps.mapjson import read_map
    from lfcs.io.trajectories.truth import write_truth_csv
    from lfcs.localization.se2 import between
    from lfcs.simulation import simple as sm

    rng = np.random.default_rng(0)
    truth = sm.waypoint_trajectory([(2.0, 2.0), (7.0, 2.5), (7.5, 6.0)], step=0.1)[:60]
    odom = sm.drifting_odometry(truth, rng=rng)
    events, at_scans = sm.simulate_log(read_map(base / "room-map.json"), truth, odom,
                                       rng=rng, n_beams=91)
    write_jsonl_log(base / "walk.jsonl", events)
    scans = [e for e in events if hasattr(e, "scan")]
    stamps = [float(e.t) for e in scans]
    at_scans = [tuple(float(v) for v in p) for p in at_scans]
    write_truth_csv(base / "truth.csv", [(t, *p) for t, p in zip(stamps, at_scans)])
    (base / "walk.clf").write_text("".join(_carmen(e) for e in events))
    (base / "walk.scans.txt").write_text("".join(_scan_line(e) for e in scans))
    rows = ["t,x,y,theta,cov_xx,cov_xy,cov_xt,cov_yy,cov_yt,cov_tt,n_extracted,n_matched,"
            "nis,lost"]
    rows += [f"{t!r},{p[0] + 0.01!r},{p[1]!r},{p[2]!r},1e-4,0,0,1e-4,0,1e-5,5,3,1.2,0"
             for t, p in zip(stamps, at_scans)]
    (base / "traj.csv").write_text("\n".join(rows) + "\n")
    rel = [f"{stamps[a]!r} {stamps[a + 3]!r} " + "{!r} {!r} 0 0 0 {!r}".format(
        *(float(v) for v in between(at_scans[a], at_scans[a + 3])))
        for a in range(len(stamps) - 3)]
    (base / "walk.relations").write_text("\n".join(rel) + "\n")


def _carmen(event) -> str:
    if not hasattr(event, "scan"):
        x, y, th = event.pose
        return f"ODOM {x!r} {y!r} {th!r} 0 0 0 {event.t!r} host 0\n"
    s, (x, y, th) = event.scan, event.odom_pose
    ranges = " ".join(f"{v:.3f}" for v in np.nan_to_num(s.ranges, posinf=80.0))
    return (f"FLASER {len(s.ranges)} {ranges} {x!r} {y!r} {th!r} {x!r} {y!r} {th!r} "
            f"{event.t!r} host 0\n")


def _scan_line(event) -> str:
    s = event.scan
    ranges = " ".join(f"{v:.3f}" for v in np.nan_to_num(s.ranges, posinf=0.0))
    return (f"{event.t!r} {s.angle_min!r} {s.angle_increment!r} {s.range_min!r} "
            f"{s.range_max!r} {len(s.ranges)} {ranges}\n")


def write_base(base: Path) -> Path:
    """The valid inputs every case shares, written once into ``base`` (kept between cases)."""
    from lfcs.testing.contract import room_map, run_inprocess

    if (base / "done").exists():
        return base
    shutil.rmtree(base, ignore_errors=True)
    base.mkdir(parents=True)
    room_map(base / "room-map.json")
    fixed = random.Random(0)
    for fmt, name in (("segments", "segments.json"),
                      ("layers", "layers.toml"), ("pipeline", "pipeline.toml"),
                      ("dxf", "room.dxf")):
        write_seed(fmt, base / name, fixed)
    _walk(base)
    for name in ("walk.jsonl", "walk.scans.txt"):
        (base / f"{name}.gz").write_bytes(gzip.compress((base / name).read_bytes(), mtime=0))
    (base / "area.geojson").write_text(json.dumps({"type": "Feature", "properties": {},
                                                   "geometry": {"type": "Polygon", "coordinates":
                                                   [[[1, 1], [5, 1], [5, 4], [1, 4], [1, 1]]]}}))
    for args in (["audit", base / "room-map.json", "--json", base / "audit.json",
                  "--resolution", "1.0", "-q"],
                 ["evaluate", base / "traj.csv", "--truth", base / "truth.csv", "--json",
                  base / "evaluation.json"]):
        res = run_inprocess(*args)
        assert res.code == 0, res
    (base / "done").write_text("")
    return base


def _commands(kind: str, src: Path, b: Path, o: Path) -> list:
    """``(args, outputs)`` of the commands that read an input of ``kind``."""
    run = ["run", "--map", b / "room-map.json", "--initial-pose", "2,2,0.1", "-q"]
    logs = [(["extract", src, "--json", o / "l.json", "-q"], [o / "l.json"]),
            (["unevenness", src, "--json", o / "u.json", "-q"], [o / "u.json"]),
            (run + ["--log", src, "--out", o / "t.csv"], [o / "t.csv"]),
            (["fit-motion", src, "--poses", b / "truth.csv", "-o", o / "f.toml"], [o / "f.toml"])]
    poses = [(["fit-motion", b / "walk.jsonl", "--poses", src], []),
             (["build-map", b / "walk.jsonl", "--poses", src, "-o", o / "m.json", "-q"],
              [o / "m.json"])]
    report = ["report", "-o", o / "r.html", "-q"]
    return {
        "trajectory": [(["evaluate", src, "--truth", b / "truth.csv", "--json", o / "e.json"],
                        [o / "e.json"]),
                       (["evaluate", src, "--relations", b / "walk.relations"], []),
                       (report + ["--audit", b / "audit.json", "--trajectory", src],
                        [o / "r.html"])] + poses,
        "truth": [(["evaluate", b / "traj.csv", "--truth", src], []),
                  (run + ["--log", b / "walk.jsonl", "--truth", src, "--out", o / "t.csv",
                          "--mcap", o / "t.mcap"], [o / "t.csv", o / "t.mcap"])] + poses,
        "relations": [(["evaluate", b / "traj.csv", "--relations", src, "--json", o / "e.json",
                        "--png", o / "e.png"], [o / "e.json", o / "e.png"])],
        "carmen": logs, "jsonl": logs, "jsonl.gz": logs,
        "scantext": logs[:2], "scantext.gz": logs[:2],
        "map": [(["validate", src], []), (["render", src, "-o", o / "r.png"], [o / "r.png"]),
                (["run", "--map", src, "--log", b / "walk.jsonl", "--initial-pose", "2,2,0.1",
                  "--out", o / "t.csv", "-q"], [o / "t.csv"]),
                (["audit", src, "--json", o / "a.json", "--resolution", "1", "-q"],
                 [o / "a.json"]),
                (["simulate", src, "--height", "1", "--seconds", "1", "-o", o / "s.jsonl",
                  "--truth", o / "s.csv", "-q"], [o / "s.jsonl", o / "s.csv"])],
        "segments": [(["validate", src], []),
                     (["convert", src, "-o", o / "m.json", "-q"], [o / "m.json"])],
        "layers": [(["validate", src], []),
                   (["convert", b / "room.dxf", "--layer-config", src, "-o", o / "m.json", "-q"],
                    [o / "m.json"])],
        "pipeline": [(run + ["--log", b / "walk.jsonl", "--config", src, "--out", o / "t.csv"],
                      [o / "t.csv"]),
                     (["fit-motion", b / "walk.jsonl", "--poses", b / "truth.csv", "--config",
                       src], [])],
        "area": [(["audit", b / "room-map.json", "--area", src, "--json", o / "a.json",
                   "--resolution", "1", "-q"], [o / "a.json"])],
        "audit": [(report + ["--audit", src], [o / "r.html"])],
        "evaluation": [(report + ["--audit", b / "audit.json", "--evaluation", src],
                        [o / "r.html"])],
        "dxf": [(["convert", src, "-o", o / "m.json", "-q"], [o / "m.json"]),
                (["validate", src], [])],
    }[kind]


_SOURCE = {"trajectory": "traj.csv", "truth": "truth.csv", "relations": "walk.relations",
           "carmen": "walk.clf", "jsonl": "walk.jsonl", "jsonl.gz": "walk.jsonl.gz",
           "scantext": "walk.scans.txt", "scantext.gz": "walk.scans.txt.gz",
           "map": "room-map.json", "segments": "segments.json", "layers": "layers.toml",
           "pipeline": "pipeline.toml", "area": "area.geojson", "audit": "audit.json",
           "evaluation": "evaluation.json", "dxf": "room.dxf"}


def make_byte_case(seed: int, index: int, workdir: Path) -> FuzzCase:
    """Case ``index`` of byte-level run ``seed``: files under ``workdir`` (its ``case``
    folder emptied first; its ``base`` folder written once)."""
    rng = random.Random(f"bytes:{seed}:{index}")
    workdir = Path(workdir)
    base = write_base(workdir / "base")
    d = workdir / "case"
    shutil.rmtree(d, ignore_errors=True)
    (d / "out").mkdir(parents=True)
    kind = rng.choice(sorted(TEXT_KINDS))
    src = d / TEXT_KINDS[kind]
    data, mutation = mutate_text((base / _SOURCE[kind]).read_bytes(), rng,
                                 gzipped=kind.endswith(".gz"))
    src.write_bytes(data)
    args, outputs = rng.choice(_commands(kind, src, base, d / "out"))
    if outputs and rng.random() < 0.1:  # output names with a byte that is not UTF-8
        named = {o: o.with_name(os.fsdecode(os.fsencode(o.stem) + b"\xff") + o.suffix)
                 for o in outputs}
        args, outputs = [named.get(a, a) for a in args], list(named.values())
        mutation += "+name"
    inputs = [src] + [p for p in base.iterdir() if p.is_file()]
    return FuzzCase(kind, mutation, [str(a) for a in args], inputs, list(outputs))
