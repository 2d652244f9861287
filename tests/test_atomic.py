import os

import pytest

from lfcs.io.files.atomic import atomic_outputs, atomic_write_text


def test_failed_write_leaves_nothing(tmp_path):
    target = tmp_path / "out.json"
    with pytest.raises(RuntimeError):
        with atomic_outputs(target) as (tmp,):
            tmp.write_text("partial")
            raise RuntimeError("boom")
    assert os.listdir(tmp_path) == []


def test_replace_existing_in_one_step(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    atomic_write_text(target, "new")
    assert target.read_text() == "new"
    assert sorted(os.listdir(tmp_path)) == ["out.txt"]


def test_multi_output_published_together(tmp_path):
    a, b = tmp_path / "m.pgm", tmp_path / "m.yaml"
    with atomic_outputs(a, b) as (ta, tb):
        ta.write_bytes(b"P5")
        tb.write_text("image: m.pgm\n")
        assert not a.exists() and not b.exists()
    assert a.read_bytes() == b"P5" and b.exists()
