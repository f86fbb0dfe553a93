"""The fate vocabulary and its classifier, from object centres alone."""

from __future__ import annotations

import numpy as np
import pytest

from mvp_tasks.fates import (
    PILE_FATES,
    BinFootprint,
    Fate,
    Lie,
    carried_objects,
    classify_fates,
    classify_lie,
    fate_changes,
    fate_counts,
    fate_moves,
    object_kind,
)

PICK = BinFootprint((0.0, 0.0), 0.30, 0.01, 0.05)
DROP = BinFootprint((0.0, 0.42), 0.24, 0.01, 0.05)


def test_each_place_gets_its_fate_in_the_documented_order():
    positions = np.array([
        [0.0, 0.0, 0.02],     # in the pick bin
        [0.0, 0.42, 0.02],    # in the drop bin
        [0.0, 0.0, 0.30],     # above the pick bin, touching the robot
        [0.158, 0.0, 0.06],   # on the pick bin's +x wall
        [0.0, 0.295, 0.06],   # on the drop bin's -y wall (the pick bin's rim ends at y = 0.18)
        [0.40, -0.40, 0.02],  # on the floor
        [0.40, -0.40, 0.30],  # in the air
        [3.0, 3.0, -0.2],     # parked
        [0.0, 0.0, 0.2],      # over 10 cm above the pick bin's walls: in the air
    ])
    fates = classify_fates(positions, on_robot={2, 7}, pick_bin=PICK, drop_bin=DROP, park_x_m=2.5)
    assert fates == [Fate.IN_BIN, Fate.DELIVERED, Fate.ON_ROBOT, Fate.PICK_BIN_WALL, Fate.DROP_BIN_WALL,
                     Fate.FLOOR, Fate.ELSEWHERE, Fate.REMOVED, Fate.ELSEWHERE]


def test_the_inside_is_the_inner_square_up_to_ten_centimetres_above_the_walls():
    edge = np.array([[0.15, 0.15, 0.0], [0.1501, 0.0, 0.02], [0.0, 0.0, 0.1499], [0.0, 0.0, -0.006]])
    assert PICK.holds(edge).tolist() == [True, False, True, False]
    assert PICK.over_walls(np.array([[0.18, 0.0, 0.0], [0.1801, 0.0, 0.0], [0.17, 0.0, 0.16]])).tolist() == [
        True, False, False]


def test_counts_cover_every_pile_fate_and_reject_others():
    counts = fate_counts({"a": "in_bin", "b": "floor", "c": "floor"})
    assert list(counts) == list(PILE_FATES) and counts["floor"] == 2 and sum(counts.values()) == 3
    with pytest.raises(ValueError, match="removed"):
        fate_counts({"a": "removed"})


def test_changes_name_new_deliveries_and_objects_that_left_both_bins():
    before = {"a": "in_bin", "b": "in_bin", "c": "delivered", "d": "floor", "e": "on_robot"}
    after = {"a": "delivered", "b": "on_robot", "c": "drop_bin_wall", "d": "floor", "e": "delivered"}
    assert fate_changes(before, after) == (["a", "e"], {"b": "on_robot", "c": "drop_bin_wall"})


def test_moves_hold_every_change_those_between_places_out_of_the_bins_too():
    before = {"a": "in_bin", "b": "on_robot", "c": "delivered", "d": "floor", "e": "in_bin"}
    after = {"a": "delivered", "b": "floor", "c": "floor", "d": "floor", "e": "in_bin"}
    assert fate_moves(before, after) == {"a": ("in_bin", "delivered"), "b": ("on_robot", "floor"),
                                         "c": ("delivered", "floor")}
    assert fate_moves(after, after) == {}


@pytest.mark.parametrize(("lo", "hi", "beneath", "lie"), [
    ((0.10, 0.10, 0.0), (0.145, 0.145, 0.04), False, Lie.CORNER),      # 5 mm off the +x and +y walls
    ((-0.149, 0.0, 0.0), (-0.10, 0.05, 0.04), True, Lie.WALL),         # a wall outranks what lies on it
    ((0.0, 0.0, 0.0), (0.05, 0.05, 0.04), True, Lie.UNDER),
    ((0.0, 0.0, 0.02), (0.05, 0.05, 0.06), False, Lie.ON_ANOTHER),
    ((0.0, 0.0, 0.0), (0.05, 0.05, 0.015), False, Lie.FLAT),
    ((0.0, 0.0, 0.0), (0.05, 0.05, 0.03), False, Lie.FREE),
    ((0.0, 0.0, 0.0), (0.139, 0.05, 0.03), False, Lie.FREE),            # 11 mm off the wall
])
def test_how_an_object_lies_from_its_bounds(lo, hi, beneath, lie):
    assert classify_lie(np.array(lo), np.array(hi), PICK, beneath) is lie


def test_an_objects_kind_is_its_name_without_slot_category_and_number():
    assert object_kind("obj02_household_cylinder_010") == "cylinder"
    assert object_kind("obj11_adversarial_holed_block_004") == "holed_block"
    assert object_kind("mesh_from_a_folder") == "mesh_from_a_folder"


def test_carried_objects_are_held_up_by_the_robot_alone():
    # 0 hangs on a finger and 1 hangs on 0; 2 touches a finger but rests on the floor; 3 touches a
    # finger and leans on 4, which rests in the pile; 5 touches a finger and nothing else but 3
    touches = {0: {1}, 1: {0}, 2: {None}, 3: {4, 5}, 4: {None, 3}, 5: {3}}
    assert carried_objects({0, 2, 3, 5}, touches) == frozenset({0, 1})
    assert carried_objects({1}, touches) == frozenset({0, 1})
    assert carried_objects({3}, touches) == carried_objects({5}, touches) == frozenset()
    assert carried_objects({7}, {}) == frozenset({7})  # touching the robot and nothing else
    assert carried_objects(set(), touches) == frozenset()
