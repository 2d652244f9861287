import json

import numpy as np
import pytest

from lfcs.errors import InputError
from lfcs.io.maps.mapjson import dumps_map, read_map, write_map
from lfcs.linemap import LineMap


def small_map():
    return LineMap.from_faces(
        start=[[0, 0], [4, 0]], end=[[4, 0], [4, 3]], normal=[[0, 1], [-1, 0]],
        covariance=[[[1e-4, 1e-6], [1e-6, 1e-5]]] * 2,
        z=[[0.0, 3.0], [-np.inf, np.inf]], layer=["walls", "glass"],
        handle=["1A", ""], transparent=[False, True], meta={"source": "test"})


def test_write_read_write_is_byte_identical(tmp_path):
    p1, p2 = tmp_path / "a.json", tmp_path / "b.json"
    m = small_map()
    write_map(m, p1)
    back = read_map(p1)
    assert back.equals(m)
    write_map(back, p2)
    assert p1.read_bytes() == p2.read_bytes()
    doc = json.loads(p1.read_text())
    assert doc["lines"][1]["z"] == [None, None]
    assert doc["$schema"].startswith("urn:lfcs:schema:map")


@pytest.mark.parametrize("mutate, needle", [
    (lambda d: d["lines"][0].update(rho="x"), "lines[0].rho"),
    (lambda d: d["lines"][1].pop("normal"), "lines[1].normal"),
    (lambda d: d["lines"][0].update(normal=[0, 2]), "unit vector"),
    (lambda d: d["lines"][0].update(colour="red"), "colour"),
])
def test_validation_names_path(tmp_path, mutate, needle):
    doc = json.loads(dumps_map(small_map()))
    mutate(doc)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(doc))
    with pytest.raises(InputError) as err:
        read_map(p)
    assert needle in str(err.value) and str(p) in str(err.value)


def test_nan_literal_rejected(tmp_path):
    p = tmp_path / "nan.json"
    text = dumps_map(small_map())
    assert '"rho": -0.0' in text
    p.write_text(text.replace('"rho": -0.0', '"rho": NaN', 1))
    with pytest.raises(InputError, match="NaN"):
        read_map(p)


def test_at_height_filters():
    m = small_map()
    assert len(m.at_height(1.0)) == 2
    assert list(m.at_height(5.0).layer) == ["glass"]
