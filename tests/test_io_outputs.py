"""lfcs.io.files.outputs: an output never overwrites an input; outputs are published together or not at all.

Unit tests of :class:`OutputGuard`, then every case of issue #14 through the
CLI (in-process: exit 2, one line, the input byte-identical, no output).
"""

import os
from pathlib import Path

import ezdxf
import pytest

from lfcs.errors import InputError
from lfcs.io.files.outputs import OutputGuard, check_writable, input_files, map_yaml_sidecars
from lfcs.testing.contract import check_contract, room_log, room_map, run_inprocess

ROOT = Path(__file__).resolve().parents[1]


# --- the guard itself -------------------------------------------------------------------------

def test_same_path_symlink_and_hard_link_are_refused(tmp_path):
    src = tmp_path / "in.json"
    src.write_text("{}")
    (tmp_path / "soft.json").symlink_to(src)
    os.link(src, tmp_path / "hard.json")
    for out in (src, tmp_path / "sub" / ".." / "in.json", tmp_path / "soft.json",
                tmp_path / "hard.json"):
        (tmp_path / "sub").mkdir(exist_ok=True)
        with pytest.raises(InputError, match="would overwrite the input"):
            OutputGuard(inputs=[src], outputs={"-o": out}).check()
    OutputGuard(inputs=[src], outputs={"-o": tmp_path / "other.json"}).check()


def test_sidecars_of_inputs_and_bag_directories(tmp_path):
    yaml = tmp_path / "g.yaml"
    yaml.write_text("image: 'g.pgm'  # the grid\nresolution: 0.05\n")
    assert map_yaml_sidecars(yaml) == [tmp_path / "g.pgm"]
    with pytest.raises(InputError, match="overwrite the input"):
        OutputGuard(inputs=[yaml], outputs=[tmp_path / "g.pgm"]).check()
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    assert bag / "metadata.yaml" in input_files(bag)
    with pytest.raises(InputError, match="overwrite the input"):
        OutputGuard(inputs=[bag], outputs=[bag / "metadata.yaml"]).check()
    with pytest.raises(InputError, match="inside the input directory"):
        OutputGuard(inputs=[bag], outputs=[bag / "new.csv"]).check()


def test_duplicate_and_unwritable_outputs(tmp_path):
    with pytest.raises(InputError, match="also the --json output"):
        OutputGuard(outputs={"--json": tmp_path / "a", "--geojson": tmp_path / "a"}).check()
    with pytest.raises(InputError, match="does not exist"):
        check_writable(tmp_path / "missing" / "a.json", "--json")
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match="is not a directory"):
        check_writable(tmp_path / "file" / "a.json")
    with pytest.raises(InputError, match="is a directory"):
        check_writable(tmp_path)
    os.mkfifo(tmp_path / "fifo")
    with pytest.raises(InputError, match="not a regular file"):
        check_writable(tmp_path / "fifo")
    with pytest.raises(InputError, match="not a regular file"):
        check_writable("/dev/null")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fifo", "file"]  # probes removed


def test_staged_publishes_all_or_nothing(tmp_path):
    a, b, c = tmp_path / "a.json", tmp_path / "b.png", tmp_path / "c.txt"
    guard = OutputGuard(outputs=[a, b, c]).check()
    with pytest.raises(RuntimeError):
        with guard.staged() as tmp:
            tmp[a].write_text("done")
            raise RuntimeError("the second writer failed")
    assert list(tmp_path.iterdir()) == []
    with guard.staged() as tmp:
        assert tmp[b].suffix == ".png" and tmp[b].parent == tmp_path
        tmp[a].write_text("A")
        tmp[b].write_text("B")
        del tmp[c]  # not written after all
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.png"]
    assert a.read_text() == "A"


def test_staged_directory_is_removed_on_failure(tmp_path):
    d = tmp_path / "pics"
    guard = OutputGuard(outputs=[d / "1.png"], directories={"--png": d}).check()
    with pytest.raises(ValueError):
        with guard.staged() as tmp:
            tmp[d / "1.png"].write_bytes(b"x")
            raise ValueError
    assert not d.exists()
    with guard.staged() as tmp:
        tmp[d / "1.png"].write_bytes(b"x")
    assert (d / "1.png").read_bytes() == b"x"


# --- every listed case through the CLI --------------------------------------------------------

@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("inputs")
    log = room_log(d / "room.clf", scans=3)
    m = room_map(d / "room.json")
    cfg = d / "pipeline.toml"
    cfg.write_text("[extractor]\nname = \"split-and-merge\"\n")
    layers = d / "layers.toml"
    layers.write_text("include = [\"*\"]\n")
    doc = ezdxf.new("R2013")
    doc.header["$INSUNITS"] = 6
    for a, b in (((0, 0), (6, 0)), ((6, 0), (6, 4)), ((6, 4), (0, 4)), ((0, 4), (0, 0))):
        doc.modelspace().add_line(a, b)
    dxf = d / "plan.dxf"
    doc.saveas(dxf)
    svg = d / "m.svg"
    svg.write_text("<svg/>")
    pgm = d / "g.pgm"
    pgm.write_bytes(b"P5\n2 2\n255\n\0\0\0\0")
    return {"log": log, "map": m, "cfg": cfg, "layers": layers, "dxf": dxf, "svg": svg,
            "pgm": pgm, "dir": d}


def _refused(files, args, victim, needle="overwrite the input"):
    res = check_contract(args, [files["dir"]], [], expect=2)
    assert needle in res.err and str(victim) in res.err, res
    return res


CASES = {
    "extract LOG --json LOG": lambda f: (["extract", f["log"], "--json", f["log"]], f["log"]),
    "unevenness X --json X": lambda f: (["unevenness", f["log"], "--json", f["log"]], f["log"]),
    "run --out LOG": lambda f: (["run", "--map", f["map"], "--log", f["log"], "--out", f["log"]],
                                f["log"]),
    "run --out MAP": lambda f: (["run", "--map", f["map"], "--log", f["log"], "--out", f["map"]],
                                f["map"]),
    "run --png MAP": lambda f: (["run", "--map", f["map"], "--log", f["log"], "--out",
                                 f["dir"] / "new.csv", "--png", f["map"]], f["map"]),
    "run --config C --out C": lambda f: (["run", "--map", f["map"], "--log", f["log"], "--config",
                                          f["cfg"], "--out", f["cfg"]], f["cfg"]),
    "run --mcap LOG": lambda f: (["run", "--map", f["map"], "--log", f["log"], "--out",
                                  f["dir"] / "new.csv", "--mcap", f["log"]], f["log"]),
    "run --mcap CONFIG": lambda f: (["run", "--map", f["map"], "--log", f["log"], "--config",
                                     f["cfg"], "--out", f["dir"] / "new.csv", "--mcap",
                                     f["cfg"]], f["cfg"]),
    "simulate --mcap MAP": lambda f: (["simulate", f["map"], "--height", "1", "-o",
                                       f["dir"] / "s.jsonl", "--truth", f["dir"] / "s.csv",
                                       "--mcap", f["map"]], f["map"]),
    "audit MAP --json MAP": lambda f: (["audit", f["map"], "--json", f["map"]], f["map"]),
    "audit PLAN.dxf --json PLAN.dxf": lambda f: (["audit", f["dxf"], "--json", f["dxf"]], f["dxf"]),
    "audit --png MAP": lambda f: (["audit", f["map"], "--json", f["dir"] / "r.json", "--png",
                                   f["map"]], f["map"]),
    "convert --layer-config L -o L": lambda f: (["convert", f["dxf"], "--layer-config",
                                                 f["layers"], "-o", f["layers"]], f["layers"]),
    "export-grid g.pgm -o g.yaml": lambda f: (["export-grid", f["pgm"], "--height", "1",
                                               "--resolution", "0.1", "-o",
                                               f["dir"] / "g.yaml"], f["pgm"]),
    "render m.svg -o m.svg": lambda f: (["render", f["svg"], "-o", f["svg"]], f["svg"]),
    "convert PLAN -o PLAN": lambda f: (["convert", f["dxf"], "-o", f["dxf"]], f["dxf"]),
    "report --audit A -o A": lambda f: (["report", "--audit", f["map"], "-o", f["map"]],
                                        f["map"]),
    "report --trajectory T -o T": lambda f: (["report", "--audit", f["map"], "--trajectory",
                                              f["log"], "-o", f["log"]], f["log"]),
    "report --signoff S -o S": lambda f: (["report", "--audit", f["map"], "--signoff",
                                           f["cfg"], "-o", f["cfg"]], f["cfg"]),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_issue_14_inputs_are_never_overwritten(files, case):
    args, victim = CASES[case](files)
    _refused(files, args, victim)


def test_links_to_inputs_are_refused(files, tmp_path):
    soft, hard = tmp_path / "soft.json", tmp_path / "hard.json"
    soft.symlink_to(files["map"])
    os.link(files["map"], hard)
    for out in (soft, hard):
        _refused(files, ["audit", files["map"], "--json", out], files["map"])


def test_run_output_inside_a_bag_directory(files, tmp_path):
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    res = check_contract(["run", "--map", files["map"], "--log", bag, "--out",
                          bag / "metadata.yaml"], [bag, files["dir"]], [], expect=2)
    assert "overwrite the input" in res.err


@pytest.mark.parametrize("args", [
    ["audit", "{map}", "--json", "{out}/a.json", "--geojson", "{out}/missing/z.geojson"],
    ["extract", "{log}", "--json", "{out}/l.json", "--png", "{out}/missing/pics"],
    ["extract", "{log}", "--json", "{out}/l.json", "--png", "{log}"],
    ["unevenness", "{log}", "--json", "{out}/u.json", "--png", "{out}/no/u.png"],
    ["run", "--map", "{map}", "--log", "{log}", "--out", "{out}/t.csv", "--png", "{out}"],
    ["run", "--map", "{map}", "--log", "{log}", "--out", "{out}/t.csv", "--mcap", "{out}/no/r.mcap"],
    ["audit", "{map}", "--json", "{out}/a.json", "--geojson", "{out}/a.json"],
])
def test_unwritable_second_output_leaves_no_first_output(files, tmp_path, args):
    argv = [a.format(map=files["map"], log=files["log"], out=tmp_path) for a in args]
    check_contract(argv, [files["dir"]], [], expect=2)
    assert list(tmp_path.iterdir()) == []


def test_a_writer_failing_late_leaves_no_output(files, tmp_path, monkeypatch):
    import lfcs.io.results.audit_outputs as ao

    def broken(*args, **kwargs):
        raise InputError(None, "disk full (simulated)")

    monkeypatch.setattr(ao, "write_geojson", broken)
    res = run_inprocess("audit", files["map"], "--json", tmp_path / "a.json", "--geojson",
                        tmp_path / "z.geojson", "--resolution", "0.5", "-q")
    assert res.code == 2 and "disk full" in res.err, res
    assert list(tmp_path.iterdir()) == []


def test_a_recording_failing_late_leaves_no_output(files, tmp_path, monkeypatch):
    pytest.importorskip("mcap")
    import lfcs.io.recording.mcap_writer as mw

    def broken(self, est, truth=None):
        raise InputError(None, "disk full (simulated)")

    monkeypatch.setattr(mw.McapRecorder, "write", broken)
    res = run_inprocess("run", "--map", files["map"], "--log", files["log"], "--out",
                        tmp_path / "t.csv", "--mcap", tmp_path / "r.mcap", "-q")
    assert res.code == 2 and "disk full" in res.err, res
    assert list(tmp_path.iterdir()) == []


def test_extract_pictures_and_json_are_published_together(files, tmp_path):
    pics = tmp_path / "pics"
    res = check_contract(["extract", files["log"], "--json", tmp_path / "l.json", "--png", pics,
                          "--png-every", "2", "-q"], [files["dir"]], [tmp_path / "l.json"],
                         expect=0)
    assert sorted(p.name for p in pics.iterdir()) == ["scan-000000.png", "scan-000002.png"], res
    assert sorted(p.name for p in tmp_path.iterdir()) == ["l.json", "pics"]


def _doc_command():
    """The example command of docs/plugins.md section 9, executed."""
    text = (ROOT / "docs" / "plugins.md").read_text()
    section = text[text.index("## 9. Commands"):]
    code = section[section.index("```python") + 9:section.index("```", section.index("```python") + 9)]
    namespace = {}
    exec(compile(code, "docs/plugins.md", "exec"), namespace)
    return namespace["count_lines"]


def test_the_documented_plugin_command_follows_the_contract(files, tmp_path):
    command = _doc_command()
    with pytest.raises(InputError, match="overwrite the input"):
        command.main([str(files["map"]), "--out", str(files["map"])], standalone_mode=False)
    empty = tmp_path / "empty.json"
    from lfcs.io.maps.mapjson import write_map
    from lfcs.linemap import LineMap

    write_map(LineMap.empty(), empty)
    out, summary = tmp_path / "n.txt", tmp_path / "s.txt"
    with pytest.raises(InputError, match="no lines"):
        command.main([str(empty), "--out", str(out), "--summary", str(summary)],
                     standalone_mode=False)
    assert not out.exists() and not summary.exists()
    command.main([str(files["map"]), "--out", str(out), "--summary", str(summary)],
                 standalone_mode=False)
    assert out.read_text() == "8\n" and summary.read_text().endswith(": 8 lines\n")  # 4 walls, 4 pillar faces
