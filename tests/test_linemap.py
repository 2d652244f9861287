import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lfcs import geometry
from lfcs.linemap import LineMap


def room():
    # 4 x 3 room, free space inside, counter-clockwise outline -> free side left
    c = np.array([[0, 0], [4, 0], [4, 3], [0, 3]], float)
    s, e = c, np.roll(c, -1, axis=0)
    return LineMap.from_faces(s, e, geometry.segment_normals(s, e),
                              z=[[0, 3], [0, 3], [0, 1], [0, 3]], layer=["w", "w", "d", "w"])


def test_from_faces_computes_rho_alpha_and_implicit():
    m = room()
    assert len(m) == 4
    # walls through the origin: rho 0; the far walls are 4 and 3 m in front of it
    np.testing.assert_allclose(m.rho, [0, 4, 3, 0], atol=1e-12)
    a, b, c = m.implicit
    centre = np.array([2.0, 1.5])
    assert np.all(a * centre[0] + b * centre[1] + c > 0)  # room centre in front of every face
    np.testing.assert_allclose(m.lengths, [4, 3, 4, 3])
    assert m.extents() == (0.0, 0.0, 4.0, 3.0)


def test_arrays_are_read_only():
    m = room()
    with pytest.raises(ValueError):
        m.rho[0] = 1.0


def test_at_height_and_select():
    m = room()
    assert len(m.at_height(2.0)) == 3 and m.at_height(2.0).meta["height"] == 2.0
    assert len(m.at_height(0.5)) == 4
    assert len(m.at_height(-1)) == 0
    assert list(m.select(m.layer == "d").layer) == ["d"]


def test_concatenate_and_empty():
    m = room()
    both = LineMap.concatenate([m, m])
    assert len(both) == 8 and both.select(np.arange(4)).equals(m)
    assert len(LineMap.empty()) == 0
    assert np.isnan(LineMap.empty().extents()[0])


@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-np.pi, np.pi))
def test_pose_inside_room_sees_every_face_in_front(x, y, th):
    m = room()
    rho_f, _ = geometry.lines_to_frame(m.rho, m.alpha, (2 + x / 2, 1.5 + y / 3, th))
    assert np.all(rho_f > 0)
