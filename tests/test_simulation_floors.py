"""The generated multi-wing floor: deterministic, at scale, walls as closed solids."""

from __future__ import annotations

import numpy as np
import shapely

from lfcs.simulation.floors import multiwing_floor


def test_the_default_floor_is_a_real_buildings_size_and_repeatable():
    floor = multiwing_floor()
    assert floor.extents() == (0.0, 0.0, 168.0, 93.0)
    assert 4_000 <= len(floor) <= 5_000
    again = multiwing_floor()
    assert floor.equals(again)
    assert not floor.equals(multiwing_floor(seed=1))


def test_faces_are_unit_normals_pointing_out_of_the_walls():
    floor = multiwing_floor(48.0, 40.0, depth=12.0)
    np.testing.assert_allclose(np.hypot(*floor.normal.T), 1.0)
    walls = floor.select(~floor.transparent)
    middle = 0.5 * (walls.start + walls.end)
    solid = shapely.union_all(shapely.polygonize(shapely.get_parts(shapely.union_all(
        shapely.linestrings(np.stack([walls.start, walls.end], 1))))))
    front = shapely.points(middle + 0.01 * walls.normal)
    back = shapely.points(middle - 0.01 * walls.normal)
    # every room has a door and every wing windows: the only closed regions of the
    # arrangement are the wall bodies, which hold the back side of each face, not its front
    assert shapely.contains(solid, back).all()
    assert not shapely.contains(solid, front).any()


def test_glass_panes_are_transparent_two_sided_and_origin_moves_the_plan():
    floor = multiwing_floor(48.0, 40.0, depth=12.0)
    glass = floor.select(floor.transparent)
    assert len(glass) > 0 and glass.two_sided.all() and set(glass.layer) == {"glass"}
    moved = multiwing_floor(48.0, 40.0, depth=12.0, origin=(1.2e4, -6.1e3))
    np.testing.assert_allclose(moved.start - (1.2e4, -6.1e3), floor.start, atol=1e-9)
    np.testing.assert_array_equal(moved.normal, floor.normal)
