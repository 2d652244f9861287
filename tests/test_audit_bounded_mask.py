"""The envelope's bounded test by rings of the face index equals the test with every face."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.audit.area_coverage import grid_cells
from lfcs.audit.envelope import bounded_fraction, bounded_mask
from lfcs.linemap import LineMap
from lfcs.simulation.floors import multiwing_floor


def test_rings_decide_as_every_face_does_on_a_floor_with_courtyards():
    floor = multiwing_floor(60.0, 40.0, depth=10.0, seed=2)     # courtyards of 15 x 20 m
    hull = shapely.convex_hull(shapely.multipoints(np.r_[floor.start, floor.end]))
    points = grid_cells(shapely.buffer(hull, 12.0), 2.3)    # and 12 m outdoors around it
    fraction = bounded_fraction(floor, points, 400.0)
    for bound in (0.5, 0.9):
        expected = fraction > bound
        assert 0 < expected.sum() < len(points)
        np.testing.assert_array_equal(bounded_mask(floor, points, 400.0, bound), expected)


@settings(max_examples=15, deadline=None, derandomize=True)
@given(st.lists(st.tuples(*[st.floats(-40, 40, allow_nan=False)] * 4), min_size=1, max_size=12),
       st.floats(5.0, 120.0), st.floats(0.1, 0.9))
def test_rings_equal_every_face_on_random_walls(segments, reach, bound):
    s = np.array([(x0, y0) for x0, y0, _, _ in segments], float)
    e = np.array([(x1, y1) for _, _, x1, y1 in segments], float)
    keep = np.hypot(*(e - s).T) > 0.05
    if not keep.any():
        return
    s, e = s[keep], e[keep]
    d = e - s
    walls = LineMap.from_faces(s, e, np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(*d.T)[:, None])
    g = np.arange(-45.0, 45.0, 4.1) + 0.013
    points = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    fraction = bounded_fraction(walls, points, reach)
    clear = np.abs(fraction - bound) > 1e-9       # a tie with the bound is a rounding matter
    got = bounded_mask(walls, points, reach, bound)
    np.testing.assert_array_equal(got[clear], (fraction > bound)[clear])


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.lists(st.tuples(*[st.floats(-8, 8, allow_nan=False)] * 4), min_size=1, max_size=10),
       st.floats(0.5, 20.0))
def test_the_compiled_fraction_equals_the_numpy_fraction(segments, reach):
    from lfcs.kernels.envelope import covered_fraction

    s = np.array([(x0, y0) for x0, y0, _, _ in segments], float)
    e = np.array([(x1, y1) for _, _, x1, y1 in segments], float)
    keep = np.hypot(*(e - s).T) > 1e-3
    if not keep.any():
        return
    s, e = s[keep], e[keep]
    d = e - s
    walls = LineMap.from_faces(s, e, np.stack([-d[:, 1], d[:, 0]], 1) / np.hypot(*d.T)[:, None])
    g = np.linspace(-9.0, 9.0, 13)
    points = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    got = covered_fraction(points, walls.start, walls.end, np.cos(walls.alpha),
                           np.sin(walls.alpha), reach)
    np.testing.assert_allclose(got, bounded_fraction(walls, points, reach), rtol=0, atol=1e-12)
