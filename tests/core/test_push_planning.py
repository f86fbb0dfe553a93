"""A push when no grasp is left: which way it goes, and whether the hand clears it (no simulator)."""

from __future__ import annotations

import numpy as np
import pytest
from test_clearance import MARGIN, WALL_TOP, _field, _hand

from mvp_tasks.arm.push_planning import (
    choose_push,
    highest_top,
    preferred_direction,
    push_clearance_height,
)
from mvp_tasks.datatypes import GridSpec, PushChoice

PRESS = 0.005


def _heights(*blocks) -> np.ndarray:
    """The observed surface: the floor (0) with square blocks (centre x, centre y, half side, top)."""
    xs, ys = GridSpec(size_m=0.34, cell_size_m=0.005).cell_centers_m()
    heights = np.zeros((len(xs), len(ys)))
    for cx, cy, half, top in blocks:
        heights[np.ix_(np.abs(xs - cx) <= half, np.abs(ys - cy) <= half)] = top
    return heights


def test_an_object_by_a_wall_goes_straight_off_it_and_one_in_a_corner_along_the_bisector():
    field = _field(_heights((0.12, 0.0, 0.025, 0.04)))
    direction, why = preferred_direction(field, (0.12, 0.0))
    assert why == "wall" and direction == pytest.approx([-1.0, 0.0])
    direction, why = preferred_direction(field, (-0.12, 0.12))
    assert why == "corner" and direction == pytest.approx(np.array([1.0, -1.0]) / np.sqrt(2))


def test_a_packed_object_goes_away_from_its_neighbour_and_a_lone_one_toward_the_centre():
    field = _field(_heights((0.0, 0.0, 0.02, 0.03), (0.05, 0.0, 0.02, 0.06)))
    direction, why = preferred_direction(field, (0.0, 0.0))
    assert why == "neighbour" and direction == pytest.approx([-1.0, 0.0], abs=1e-9)
    direction, why = preferred_direction(_field(_heights((0.05, 0.05, 0.02, 0.03))), (0.05, 0.05))
    assert why == "open" and direction == pytest.approx(np.array([-1.0, -1.0]) / np.sqrt(2))


def test_a_box_against_a_wall_is_dragged_off_it_with_the_fingertips_pressed_into_its_top():
    hand = _hand(opening=0.0)
    field = _field(_heights((0.12, 0.0, 0.025, 0.04)))
    push = choose_push(hand, field, (0.12, 0.0), 0.08, PRESS, 0.0, 0.012)
    assert push is not None and push.why == "wall"
    assert push.direction_xy == pytest.approx([-1.0, 0.0]) and push.end_xy == pytest.approx([0.04, 0.0])
    assert push.tcp_z_m == pytest.approx(0.04 - PRESS - hand.finger_dz.min())  # the fingertips 5 mm into it
    assert np.sin(push.yaw_rad - np.pi / 2) == pytest.approx(0.0, abs=1e-9)  # the finger axis across the push
    for s in np.linspace(0.0, 1.0, 9):
        xy = push.start_xy + s * (push.end_xy - push.start_xy)
        assert push_clearance_height(hand, field, xy, push.yaw_rad, 0.0) <= push.tcp_z_m + 1e-9


def test_the_clearance_lets_the_fingers_touch_the_surface_but_not_the_walls_or_the_palm():
    hand = _hand(opening=0.0)
    finger_bottom = hand.finger_dz.min()
    under_fingers = _field(_heights((0.0, 0.0, 0.004, 0.03)))  # 3 cm: above the fingertips, below the palm
    # the fingers' lowest point may go down into it, to the floor + clearance
    assert push_clearance_height(hand, under_fingers, (0.0, 0.0), 0.0, 0.0) == pytest.approx(
        0.005 - finger_bottom)
    # a finger over the wall must clear its top
    assert push_clearance_height(hand, _field(), (0.15 - MARGIN + 0.001, 0.0), 0.0, 0.0) == pytest.approx(
        WALL_TOP + 0.005 - finger_bottom)
    # a tall object under the palm lifts the hand
    under_palm = _field(_heights((0.06, 0.0, 0.01, 0.12)))
    assert push_clearance_height(hand, under_palm, (0.0, 0.0), 0.0, 0.0) == pytest.approx(0.12 - 0.058)


def test_a_flat_object_or_one_seen_through_is_pushed_as_low_as_the_fingers_clear_the_floor():
    hand = _hand(opening=0.0)
    over_floor = 0.005 - hand.finger_dz.min()  # the fingertips 5 mm over the floor
    for top in (0.008, 0.0):  # a flat object; the floor seen through a transparent one
        push = choose_push(hand, _field(_heights((0.12, 0.0, 0.025, top))), (0.12, 0.0), 0.08, PRESS, 0.0, 0.012)
        assert push is not None and push.why == "wall"
        assert push.tcp_z_m == pytest.approx(max(over_floor, 0.012))  # not down to top - press, into the floor


def test_no_push_where_the_palm_would_strike_every_way_or_nothing_was_seen():
    hand = _hand(opening=0.0)
    walled_in = _field(_ring_of_towers())
    assert choose_push(hand, walled_in, (0.0, 0.0), 0.08, PRESS, 0.0, 0.012) is None
    unseen = np.full((68, 68), np.nan)
    assert choose_push(hand, _field(unseen), (0.0, 0.0), 0.08, PRESS, 0.0, 0.012) is None


def _ring_of_towers() -> np.ndarray:
    """A 3 cm block at the centre, 15 cm towers from 4 cm out to 12 cm all round."""
    xs, ys = GridSpec(size_m=0.34, cell_size_m=0.005).cell_centers_m()
    r = np.maximum(np.abs(xs[:, None]), np.abs(ys[None, :]))
    return np.where(r <= 0.02, 0.03, np.where((r >= 0.04) & (r <= 0.12), 0.15, 0.0))


def test_a_push_choice_checks_its_fields():
    with pytest.raises(ValueError, match="direction_xy must be a unit vector"):
        PushChoice(np.zeros(2), np.array([1.0, 1.0]), 0.08, 0.03, 0.0, "wall")
    with pytest.raises(ValueError, match="why must be one of"):
        PushChoice(np.zeros(2), np.array([1.0, 0.0]), 0.08, 0.03, 0.0, "somewhere")


def test_with_no_cell_to_pick_the_highest_object_inside_the_bin_is_pushed():
    """Not a wall's top or its inner face (within the 1 cm margin), not the floor: the top of the
    highest object inside; nothing when the bin looks empty."""
    heights = _heights((0.0, 0.0, 0.34, 0.002), (0.05, -0.08, 0.01, 0.03), (-0.1, 0.1, 0.01, 0.05))
    xs, ys = GridSpec(size_m=0.34, cell_size_m=0.005).cell_centers_m()
    heights[np.abs(xs) > 0.15, :] = WALL_TOP  # the walls' tops, and beyond
    heights[np.ix_(np.abs(xs - 0.1475) < 1e-6, np.abs(ys) < 0.05)] = 0.09  # a spike on a wall's face
    assert np.abs(highest_top(_field(heights)) - (-0.1, 0.1)).max() <= 0.01  # on the 5 cm block
    heights[np.ix_(np.abs(xs) <= 0.15, np.abs(ys) <= 0.15)] = 0.003
    assert highest_top(_field(heights)) is None and highest_top(_field()) is None
