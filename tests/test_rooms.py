"""Rooms: derived from a plan's free space cut at its doors, named from its text labels."""

from __future__ import annotations

import numpy as np
import shapely

from lfcs.mapping.rooms import derive_rooms, per_room_fractions, room_name


def _plan():
    """Rooms [0,4]x[0,3] and [4,7]x[0,3] parted by a single-line wall at x = 4 with a 0.9 m
    door (y 1.0-1.9), and a corridor [0,7]x[3,5.5] behind a wall at y = 3 with a 2 m opening
    (x 0.5-2.5) onto the left room."""
    walls = [((0, 0), (7, 0)), ((7, 0), (7, 5.5)), ((7, 5.5), (0, 5.5)), ((0, 5.5), (0, 0)),
             ((4, 0), (4, 1.0)), ((4, 1.9), (4, 3)), ((0, 3), (0.5, 3)), ((2.5, 3), (7, 3))]
    free = shapely.box(0, 0, 7, 5.5)
    return free, np.array(walls, float)


def test_rooms_are_cut_at_doors_and_named_from_labels():
    free, walls = _plan()
    labels = [{"text": "Office", "at": [2.0, 1.5]}, {"text": "WC", "at": [5.5, 2.0]},
              {"text": "9 m2", "at": [5.5, 1.5]}]
    rooms = derive_rooms(free, walls, labels)
    by_name = {r["name"]: shapely.Polygon(r["polygon"]) for r in rooms}
    # the 0.9 m door parts the WC from the office; the 2 m opening does not part the corridor
    assert set(by_name) == {"Office", "WC"}
    assert abs(by_name["WC"].area - 9.0) < 0.5
    assert abs(by_name["Office"].area - (12.0 + 17.5)) < 0.5
    assert not shapely.intersects(by_name["WC"], shapely.Point(2.0, 4.0))
    # rooms do not overlap, and together they are the free space but for the doorway's edges
    assert shapely.area(shapely.intersection(by_name["WC"], by_name["Office"])) < 1e-9
    assert abs(sum(p.area for p in by_name.values()) - free.area) < 0.1


def test_unnamed_rooms_are_numbered_in_reading_order():
    free, walls = _plan()
    rooms = derive_rooms(free, walls, [], room_gap=2.2)  # the 2 m opening closes too
    names = {r["name"]: shapely.Polygon(r["polygon"]).representative_point() for r in rooms}
    assert sorted(names) == ["room 1", "room 2", "room 3"]
    assert names["room 1"].y > 3                             # the corridor: the top
    assert names["room 2"].x < names["room 3"].x             # then left to right
    assert derive_rooms(shapely.Polygon(), walls) == []


def test_room_name_leaves_areas_and_numbers_out_and_joins_names():
    def lab(text, x, y):
        return {"text": text, "at": [x, y]}

    assert room_name([lab("60 m2", 0, 0), lab("Fællesrum", 0, 1)]) == "Fællesrum"
    assert room_name([lab("12,5 m²", 0, 0), lab("101", 1, 0)]) is None
    assert room_name([lab("Hall", 0, 0), lab("KITCHEN", 0, 2), lab("Hall", 3, 0)]) == \
        "KITCHEN / Hall"


def test_per_room_fractions_of_derived_rooms():
    free, walls = _plan()
    rooms = derive_rooms(free, walls, [{"text": "WC", "at": [5.5, 2.0]}])
    cells = np.array([[5.5, 1.5], [6.5, 0.5], [2.0, 1.0]])
    out = per_room_fractions(rooms, cells, np.array([2, 0, 2]), 2)
    wc = next(r for r in out if r["name"] == "WC")
    assert wc == {"name": "WC", "cells": 2, "fraction": 0.5}


def test_a_label_on_furniture_names_the_room_around_it():
    """Rooms [0,6]x[0,4] and [6,9]x[0,4] parted at x = 6 by a wall with a 0.9 m door
    (y 2.5-3.4); a desk [1,3]x[2,2.8] stands free in the left room, another [4,6]x[0,0.8]
    against its walls.  Labels are centred on the desks, as plans draw them."""
    walls = np.array([((0, 0), (9, 0)), ((9, 0), (9, 4)), ((9, 4), (0, 4)), ((0, 4), (0, 0)),
                      ((6, 0), (6, 2.5)), ((6, 3.4), (6, 4))], float)
    desks = shapely.union_all([shapely.box(1, 2, 3, 2.8), shapely.box(4, 0, 6, 0.8)])
    free = shapely.difference(shapely.box(0, 0, 9, 4), desks)
    labels = [{"text": "Office", "at": [2.0, 2.4]}, {"text": "Desk 2", "at": [5.0, 0.4]},
              {"text": "Store", "at": [7.5, 2.0]}]
    # the desks left out of the free space, the labels on them lie in no room
    assert sorted(r["name"] for r in derive_rooms(free, walls, labels)) == ["Store", "room 1"]
    rooms = derive_rooms(free, walls, labels, furniture=desks)
    by_name = {r["name"]: shapely.Polygon(r["polygon"]) for r in rooms}
    assert set(by_name) == {"Office / Desk 2", "Store"}
    office, store = by_name["Office / Desk 2"], by_name["Store"]
    # the desks (2.8 m²) are the office's floor; the larger room takes the doorway
    assert shapely.covers(office, desks)
    assert abs(office.area - 24.0) < 0.5 and abs(store.area - 12.0) < 0.5
    assert abs(office.area + store.area - 36.0) < 1e-6
    assert shapely.area(shapely.intersection(office, store)) < 1e-9
    assert not shapely.intersects(store, shapely.box(1, 2, 3, 2.8))
