"""Ray casting against segments and circles: compiled kernel vs numpy reference, exact geometry."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.simulation.raycast import cast_rays, cast_rays_reference


def test_known_answers_occlusion_between_wall_and_person():
    # wall x = 5 (from y=-10 to 10), a person (r = 0.2) centred at (2, 0)
    starts, ends = np.array([[5.0, -10.0]]), np.array([[5.0, 10.0]])
    centers, radii = np.array([[2.0, 0.0]]), np.array([0.2])
    angles = np.array([0.0, math.atan2(3.0, 5.0), math.pi])
    for fn in (cast_rays, cast_rays_reference):
        r = fn((0.0, 0.0), angles, starts, ends, centers, radii)
        assert r[0] == np.float64(1.8) or abs(r[0] - 1.8) < 1e-12     # the person occludes
        assert abs(r[1] - math.hypot(5.0, 3.0)) < 1e-12                # the wall beside him
        assert r[2] == np.inf                                          # nothing behind


def test_origin_inside_circle_hits_its_exit():
    r = cast_rays((0.0, 0.0), np.array([0.3]), np.zeros((0, 2)), np.zeros((0, 2)),
                  np.array([[0.0, 0.0]]), np.array([0.5]))
    assert abs(r[0] - 0.5) < 1e-12


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 30), st.integers(0, 20))
def test_kernel_agrees_with_reference(seed, n_seg, n_circ):
    rng = np.random.default_rng(seed)
    starts, ends = rng.uniform(-10, 10, (n_seg, 2)), rng.uniform(-10, 10, (n_seg, 2))
    centers, radii = rng.uniform(-10, 10, (n_circ, 2)), rng.uniform(0.05, 1.0, n_circ)
    angles = rng.uniform(-math.pi, math.pi, 97)
    origin = rng.uniform(-3, 3, 2)
    a = cast_rays(origin, angles, starts, ends, centers, radii)
    b = cast_rays_reference(origin, angles, starts, ends, centers, radii)
    assert np.array_equal(np.isinf(a), np.isinf(b))
    fin = np.isfinite(a)
    assert np.allclose(a[fin], b[fin], rtol=0, atol=1e-9)
