"""The simulated world: people's cross-sections by height, clutter below the LFCS, walking."""

import numpy as np
import pytest

from lfcs.simulation.simple import room_map
from lfcs.simulation.people import Crowd, cross_section
from lfcs.simulation.paper_rooms import paper_room
from lfcs.simulation.world import make_world


def test_cross_section_by_height():
    pos, th, s, ph = np.array([[1.0, 2.0]]), np.array([0.0]), np.array([1.8]), np.array([0.0])
    c, r = cross_section(0.1, pos, th, s, ph)           # two legs 0.1 m either side
    assert r.tolist() == [0.06, 0.06]
    assert np.allclose(sorted(c[:, 1]), [1.9, 2.1])
    c, r = cross_section(1.0, pos, th, s, ph)           # torso
    assert r.tolist() == [0.18] and np.allclose(c, pos)
    c, r = cross_section(1.7, pos, th, s, ph)           # head
    assert r.tolist() == [0.09]
    c, r = cross_section(2.0, pos, th, s, ph)           # above the head: invisible
    assert r.size == 0


def test_clutter_stands_below_the_cross_section_and_is_unmapped():
    rng = np.random.default_rng(4)
    world = make_world(room_map(12, 10, pillars=()), clutter=10, rng=rng)
    n_boxes = len(world.clutter_top) // 4
    assert n_boxes == round(10 * world.free_area / 100)
    assert world.clutter_top.max() <= 1.2
    assert len(world.at_height(2.0)[0]) == 4                      # walls only up there
    assert len(world.at_height(0.3)[0]) == 4 + 4 * n_boxes


def test_people_walk_in_free_space_and_never_through_walls():
    rng = np.random.default_rng(2)
    world = make_world(room_map(10, 8, pillars=()))
    crowd = Crowd(world, 12, rng)
    start = crowd.positions.copy()
    for _ in range(200):
        crowd.step(0.05)
        assert (world.distance_to_obstacles(crowd.positions) > 0.2).all()
        assert ((crowd.positions > 0) & (crowd.positions < (10, 8))).all()
    moved = np.linalg.norm(crowd.positions - start, axis=1)
    assert np.median(moved) > 1.0                                   # ~10 s of walking


def test_paper_room_lfcs_map_is_the_walls_and_low_map_has_the_contour():
    m = paper_room(20.0, np.random.default_rng(0))
    assert len(m.at_height(2.0)) == 4
    assert len(m.at_height(0.5)) > 20


def test_rooms_in_the_map_are_the_walkable_area():
    import shapely

    lm = room_map(12, 10, pillars=())
    rooms = [{"name": "WEST", "polygon": [[0, 0], [5, 0], [5, 10], [0, 10]]}]
    world = make_world(lm.with_meta(rooms=rooms))
    assert 40 < world.free_area < 50  # 5 x 10 m less the 5 cm clearance, not the whole room
    pts = world.sample_free(np.random.default_rng(1), 200)
    assert (pts[:, 0] < 5).all() and (pts[:, 0] > 0).all()
    # the free space can also be given: it wins over the map's rooms
    east = shapely.box(7, 1, 11, 9)
    world = make_world(lm.with_meta(rooms=rooms), free=east)
    assert world.free.equals(east)
    assert (world.sample_free(np.random.default_rng(2), 50)[:, 0] > 7).all()
    # without rooms: the enclosure of the walls
    assert make_world(lm).free_area > 100


def test_paper_corridor_fixtures_heights_and_counts():
    from lfcs.simulation.paper_rooms import paper_corridor

    bare = paper_corridor(20.0, 2.5)
    fitted = paper_corridor(20.0, 2.5, door_frames=1.0, signs=2.0, rng=np.random.default_rng(1))
    assert len(bare) == 4
    # 2 walls x 2 doors per 20 m x 2 jambs, 4 faces each; 4 signs, 4 faces each
    assert len(fitted) == 4 + 2 * 2 * 2 * 4 + 4 * 4
    assert len(fitted.at_height(2.0)) == len(fitted)        # jambs to 2.2 m, signs from 1.9
    assert len(fitted.at_height(2.3)) == 4 + 4 * 4          # signs, no jambs above 2.2 m
    assert len(fitted.at_height(0.5)) == 4 + 2 * 2 * 2 * 4  # jambs, no signs below 1.9 m
    assert len(fitted.at_height(2.6)) == 4


def test_paper_corridor_zero_fixtures_is_the_bare_corridor():
    from lfcs.simulation.paper_rooms import paper_corridor

    bare = paper_corridor(20.0, 2.5)
    rng = np.random.default_rng(5)
    state = rng.bit_generator.state
    zero = paper_corridor(20.0, 2.5, door_frames=0.0, signs=0.0, doorways=0.0, rng=rng)
    assert rng.bit_generator.state == state                 # nothing drawn
    for name in ("start", "end", "normal", "z", "rho", "alpha"):
        assert np.array_equal(getattr(zero, name), getattr(bare, name)), name
    assert "rooms" not in zero.meta


def test_paper_corridor_doorways_open_on_offices_below_the_lintel():
    from lfcs.simulation.paper_rooms import DOORWAY, paper_corridor

    lm = paper_corridor(20.0, 2.5, doorways=1.0, rng=np.random.default_rng(3))
    # per long wall 2 offices: 3 wall pieces, 2 lintels, 2 x 3 office walls; 2 end walls
    assert len(lm) == 2 + 2 * (3 + 2 + 6)
    lintel = lm.z[:, 0] == DOORWAY["lintel"]
    assert lintel.sum() == 4 and len(lm.at_height(2.0)) == len(lm) - 4
    widths = np.hypot(*(lm.end[lintel] - lm.start[lintel]).T)
    assert np.allclose(widths, DOORWAY["width"])
    # every normal faces free space: walls along the corridor (its own, the offices' far
    # walls) face its axis, an office's side walls face the office (its door's centre)
    mid, n = (lm.start + lm.end) / 2, lm.normal
    along = np.abs(n[:, 1]) > 0.99
    assert (np.sign(n[along, 1]) == np.sign(1.25 - mid[along, 1])).all()
    doors = ((lm.start + lm.end) / 2)[lintel, 0]
    side = ~along & (mid[:, 0] > 0) & (mid[:, 0] < 20)
    assert side.sum() == 8
    front = mid[side, 0] + 0.01 * n[side, 0]
    assert (np.abs(front[:, None] - doors[None]).min(1) < DOORWAY["room_width"] / 2).all()
    # people walk in the corridor only, as much of it as without doorways
    world, bare = make_world(lm), make_world(paper_corridor(20.0, 2.5))
    assert abs(world.free_area - bare.free_area) < 0.02 * bare.free_area
    pts = world.sample_free(np.random.default_rng(0), 200)
    assert ((pts[:, 1] > 0) & (pts[:, 1] < 2.5)).all()
    paper_corridor(20.0, 2.5, doorways=5.0, rng=np.random.default_rng(0))   # 2 m bays fit
    with pytest.raises(ValueError, match="do not fit"):
        paper_corridor(20.0, 2.5, doorways=9.0, rng=np.random.default_rng(0))
