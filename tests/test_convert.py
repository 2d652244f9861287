import numpy as np
import pytest

from lfcs.errors import InputError
from lfcs.geometry import lines_to_frame
from lfcs.mapping.convert import plan_to_linemap
from lfcs.mapping.plan import Plan


def ring(x0, y0, x1, y1):
    return [[[x0, y0], [x1, y0]], [[x1, y0], [x1, y1]], [[x1, y1], [x0, y1]], [[x0, y1], [x0, y0]]]


def test_room_in_double_walls_lines_rho_alpha_and_covariance():
    seg = ring(0, 0, 10, 8) + ring(0.3, 0.3, 9.7, 7.7)
    plan = Plan.from_segments(seg, layer=["walls"] * 8, z=[[0, 3]] * 8, sigma=[0.02] * 8,
                              handle=[f"H{i}" for i in range(8)], source="t.json")
    lm, rep = plan_to_linemap(plan)
    assert len(lm) == 8 and rep.lines == 8 and rep.layers == {"walls": 8}
    assert np.allclose(lm.z, [[0, 3]] * 8) and set(lm.handle) == {f"H{i}" for i in range(8)}
    # seen from the room centre, the inner faces are in front (rho_f > 0), outer ones behind
    rho_f, _ = lines_to_frame(lm.rho, lm.alpha, (5, 4, 0))
    inner = np.isin(lm.handle, [f"H{i}" for i in range(4, 8)])
    assert (rho_f[inner] > 0).all() and (rho_f[~inner] < 0).all()
    bottom_inner = lm.select(lm.handle == "H4")
    assert np.isclose(bottom_inner.rho[0], -0.3) and np.isclose(bottom_inner.alpha[0], -np.pi / 2)
    assert np.allclose(bottom_inner.normal[0], [0, 1])
    L = 9.4
    assert np.isclose(bottom_inner.covariance[0, 1, 1], 2 * 0.02 ** 2 / L ** 2)
    assert rep.extents == (0.0, 0.0, 10.0, 8.0)
    assert lm.meta["units"] == "m" and lm.meta["rules"]["solid-boundary"] == 8


def test_single_line_wall_gives_two_faces_at_heights():
    plan = Plan.from_segments([[[0, 0], [5, 0]]], z=[[0, 2.1]])
    lm, rep = plan_to_linemap(plan)
    assert len(lm) == 2 and lm.two_sided.all()
    assert sorted(lm.normal[:, 1].tolist()) == [-1, 1]
    assert len(lm.at_height(1.0)) == 2 and len(lm.at_height(2.5)) == 0


def test_cleanup_counts_reach_the_report():
    seg = [[[0, 0], [2, 0]], [[2, 0], [5, 0]], [[7, 7], [7, 7]]]
    lm, rep = plan_to_linemap(Plan.from_segments(seg))
    assert (rep.cleanup.before, rep.cleanup.after, rep.cleanup.merged,
            rep.cleanup.dropped_short) == (3, 1, 1, 1)
    assert len(lm) == 2 and np.allclose(lm.lengths, 5)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates_name_the_entity(bad):
    plan = Plan.from_segments([[[0, 0], [1, 0]], [[0, bad], [1, 1]]], handle=["A1", "B2"],
                              source="plan.dxf")
    with pytest.raises(InputError, match=r"plan.dxf: 1 segment\(s\) with NaN or infinite "
                                         r"coordinates \(first: entity B2\)"):
        plan_to_linemap(plan)


def test_empty_and_all_degenerate_plans():
    with pytest.raises(InputError, match="no segments"):
        plan_to_linemap(Plan.from_segments(np.zeros((0, 2, 2)), source="e.json"))
    with pytest.raises(InputError, match="after clean-up"):
        plan_to_linemap(Plan.from_segments([[[0, 0], [0.001, 0]]], source="e.json"))


def test_conversion_is_pure_and_deterministic():
    seg = np.array(ring(0, 0, 4, 3), float)
    plan = Plan.from_segments(seg.copy())
    a, _ = plan_to_linemap(plan)
    b, _ = plan_to_linemap(plan)
    assert a.equals(b) and np.array_equal(plan.segments, seg)
