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


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 40), st.integers(0, 20), st.sampled_from(
    ["random", "scan", "on_segment", "in_circle", "short_segments"]))
def test_culled_kernel_gives_the_brute_force_bytes(seed, n_seg, n_circ, case):
    """Angular culling tests fewer shapes per ray but must find the very same first hits,
    also from an origin on a segment, inside a circle, or against tiny segments."""
    from lfcs.kernels.raycast import cast_culled, cast_kernel

    rng = np.random.default_rng(seed)
    starts = rng.uniform(-10, 10, (n_seg, 2))
    ends = (starts + rng.uniform(-1e-6, 1e-6, (n_seg, 2)) if case == "short_segments"
            else rng.uniform(-10, 10, (n_seg, 2)))
    centers, radii = rng.uniform(-10, 10, (n_circ, 2)), rng.uniform(0.05, 1.0, n_circ)
    origin = rng.uniform(-3, 3, 2)
    if case == "on_segment" and n_seg:
        origin = starts[0] + 0.3 * (ends[0] - starts[0])
    if case == "in_circle" and n_circ:
        origin = centers[0] + 0.5 * radii[0] * np.array([0.6, 0.8])
    angles = (np.linspace(-math.pi, math.pi, 361) + rng.normal(0, 0.002, 361) if case == "scan"
              else rng.uniform(-7, 7, 97))
    a = cast_kernel(origin[0], origin[1], angles, starts, ends, centers, radii)
    b = cast_culled(origin[0], origin[1], angles, starts, ends, centers, radii)
    assert np.array_equal(a, b)


def test_pseudo_angle_is_monotonic_in_the_angle():
    from lfcs.kernels.raycast import pseudo_angle

    a = np.linspace(0, 2 * math.pi, 10001)[:-1]
    p = np.array([pseudo_angle(math.cos(x), math.sin(x)) for x in a])
    assert p[0] == 0.0 and np.all(np.diff(p) > 0) and p[-1] < 4.0
    axes = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))   # floats, as the kernels call it
    assert [pseudo_angle(*d) for d in axes] == [0, 1, 2, 3]
