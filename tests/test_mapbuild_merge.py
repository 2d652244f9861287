"""The indexed face merge gives the faces of the straightforward one; faces_not_in."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from mapbuild_reference import reference_merge_faces
from lfcs.linemap import LineMap
from lfcs.localization.mapbuild.build import FaceAccumulator, MapBuildParams, place_lines
from lfcs.localization.mapbuild.merge import face_points, faces_not_in, merge_faces
from lfcs.simulation import simple as sm


def _pieces(rng, n_walls=12, per_wall=15):
    """Faces cut from ``n_walls`` walls, each piece a little off its wall's line and
    orientation (angles near +-pi too, where orientation wraps), with observation labels."""
    rho = np.repeat(rng.uniform(-20, 20, n_walls), per_wall) + rng.normal(0, 0.03,
                                                                          n_walls * per_wall)
    base = rng.choice([-math.pi, -math.pi / 2, 0.0, math.pi / 2, math.pi - 1e-3], n_walls)
    alpha = np.asarray(np.mod(np.repeat(base, per_wall) + rng.normal(0, 0.03, rho.size)
                              + math.pi, 2 * math.pi) - math.pi)
    lo = np.repeat(rng.uniform(-10, 10, n_walls), per_wall) + rng.uniform(0, 8, rho.size)
    hi = lo + rng.uniform(0.2, 3.0, rho.size)
    face = rng.integers(0, rho.size, 4 * rho.size)
    return face, rho, alpha, lo, hi


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2 ** 31 - 1))
def test_indexed_merge_equals_the_straightforward_one(seed):
    face, rho, alpha, lo, hi = _pieces(np.random.default_rng(seed))
    p = MapBuildParams()
    ours = merge_faces(face, rho, alpha, lo.copy(), hi.copy(), p)
    ref = reference_merge_faces(face, rho, alpha, lo.copy(), hi.copy(), p)
    np.testing.assert_array_equal(ours, ref)


def test_indexed_merge_equals_the_straightforward_one_on_built_faces():
    """The faces a walk through a room with pillars leaves (poses 3 cm / 0.01 rad off)."""
    from lfcs.localization.config import PipelineConfig, build_components
    from lfcs.plugins.manager import get_plugin_manager, load_registries

    ex = build_components(PipelineConfig(), load_registries(get_plugin_manager())).extractor.obj
    rng = np.random.default_rng(4)
    room = sm.room_map(pillars=((6.5, 5.0, 0.6), (3.0, 4.0, 0.4)))
    acc = FaceAccumulator()
    for k, p in enumerate(sm.waypoint_trajectory([(2, 2), (8, 2), (8, 6), (2, 6)], step=0.2)):
        placed = p + rng.normal(0, [0.03, 0.03, 0.01])
        ob = ex.extract(sm.raycast(room, p, rng=rng))
        acc.add(k * 0.1, *place_lines(ob, placed), ob.n_points, placed[:2])
    t, face, *_ = acc.observations()
    lines = acc.face_lines()
    assert acc.n_faces >= len(np.unique(merge_faces(face, *lines, acc.params))) + 10
    np.testing.assert_array_equal(merge_faces(face, *lines, acc.params),
                                  reference_merge_faces(face, *lines, acc.params))


def test_merge_joins_pieces_of_one_wall_and_keeps_both_faces_of_it():
    # y = 1 seen from below in three overlapping pieces, and from above once
    rho = np.array([1.0, 1.02, 0.99, -1.0])
    alpha = np.array([math.pi / 2, math.pi / 2, math.pi / 2, -math.pi / 2])
    lo, hi = np.array([0.0, 1.5, 3.2, -4.0]), np.array([2.0, 3.5, 5.0, 0.0])
    label = merge_faces(np.array([0, 0, 0, 1, 2, 3]), rho, alpha, lo, hi, MapBuildParams())
    np.testing.assert_array_equal(label, [0, 0, 0, 0, 0, 3])


def test_faces_not_in_known_answer():
    old = LineMap.from_faces(np.array([(0.0, 1.0), (0.0, 3.0), (5.0, 0.0)]),
                             np.array([(4.0, 1.0), (4.0, 3.0), (5.0, 4.0)]),
                             np.array([(0.0, -1.0), (0.0, -1.0), (-1.0, 0.0)]))
    # the first wall again (3 cm off), the second seen from its other side, nothing at x = 5
    new = LineMap.from_faces(np.array([(1.0, 1.03), (0.0, 3.0)]), np.array([(6.0, 1.03),
                                                                            (4.0, 3.0)]),
                             np.array([(0.0, -1.0), (0.0, 1.0)]))
    np.testing.assert_array_equal(faces_not_in(old, new, MapBuildParams()), [False, True, True])
    assert faces_not_in(old, LineMap.empty(), MapBuildParams()).all()


def test_face_points_known_answer():
    np.testing.assert_allclose(face_points(2.0, math.pi / 2, -1.0, 3.0),
                               [(1.0, 2.0), (-3.0, 2.0)], atol=1e-12)
    with pytest.raises(ValueError):
        face_points(np.zeros(2), np.zeros(3), 0.0, 1.0)
