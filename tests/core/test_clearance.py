"""The hand's clearance over walls, floor and an observed surface, on hand-made shapes and height maps."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from mvp_tasks.arm.clearance import (
    HandShape,
    choose_executable,
    footprint_samples,
    grasp_heights,
    lowest_tcp_height,
    lowest_tcp_heights,
    yaw_options,
)
from mvp_tasks.datatypes import ExecutionRule, GridSpec, HeightField
from mvp_tasks.interfaces import Grasp

WALL_TOP = 0.05
BIN_HALF = 0.15
MARGIN = 0.01


def _box(cx, cy, hx, hy, z_bottom):
    corners = np.array([[cx + sx * hx, cy + sy * hy, z] for sx in (-1, 1) for sy in (-1, 1)
                        for z in (z_bottom, z_bottom + 0.01)])
    return footprint_samples(corners)


def _hand(opening=0.04, camera=False):
    """Fingers 1 cm thick (along the finger axis, x at angle 0) and 2 cm wide, reaching 1 cm below
    the TCP; a palm 20 cm x 6 cm, 5.8 cm above it; with ``camera`` a 2 cm block on the palm's +y
    side, 2 cm above the TCP."""
    rigid = [_box(0.0, 0.0, 0.10, 0.03, 0.058)]
    if camera:
        rigid.append(_box(0.0, 0.05, 0.02, 0.02, 0.02))
    fingers = [_box(side * (opening / 2 + 0.005), 0.0, 0.005, 0.01, -0.01) for side in (-1, 1)]
    sides = np.concatenate([np.full(len(f[0]), side) for f, side in zip(fingers, (-1, 1))])
    return HandShape(np.concatenate([r[0] for r in rigid]), np.concatenate([r[1] for r in rigid]),
                     np.concatenate([f[0] for f in fingers]), np.concatenate([f[1] for f in fingers]), sides,
                     opening)


def _rule(min_grip_depth_m):
    """Asked 2 cm below the surface, opened 2 cm wider than the grasp (at most 8 cm), no TCP floor."""
    return ExecutionRule(grasp_depth_m=0.02, min_grip_depth_m=min_grip_depth_m, width_margin_m=0.02,
                         max_opening_m=0.08, min_tcp_height_m=0.0)


def _field(heights=None):
    return HeightField(BIN_HALF, WALL_TOP, MARGIN, (0.0, 0.0), heights, GridSpec(size_m=0.34, cell_size_m=0.005))


def test_footprint_samples_cover_the_shape_with_its_lowest_point():
    xy, dz = footprint_samples(np.array([[0, 0, 0.03], [0.02, 0, 0.01], [0, 0.02, 0.02], [0.02, 0.02, 0.05]]))
    assert np.all(dz == 0.01)
    assert xy.min(0) == pytest.approx([0, 0]) and xy.max(0) == pytest.approx([0.02, 0.02])
    assert len(xy) >= 36  # every 4 mm over 2 cm x 2 cm, and the corners


def test_fingers_open_along_the_finger_axis():
    hand = _hand(opening=0.04)
    offsets, dz = hand.footprint(0.0, 0.06)
    fingers = offsets[len(hand.rigid_xy):]
    assert np.abs(fingers[:, 0]).min() == pytest.approx(0.03)   # inner faces at +-opening / 2
    assert np.abs(fingers[:, 0]).max() == pytest.approx(0.04)
    turned, _ = hand.footprint(np.pi / 2, 0.06)
    assert np.abs(turned[len(hand.rigid_xy):, 1]).min() == pytest.approx(0.03)


def test_a_grasp_beside_a_wall_clears_it_only_with_the_fingers_along_it():
    hand, field = _hand(), _field()
    xy = (BIN_HALF - 0.025, 0.0)  # 2.5 cm from the +x wall
    across = lowest_tcp_height(hand, field, xy, 0.0, 0.04, fixture_clearance_m=0.005)
    along = lowest_tcp_height(hand, field, xy, np.pi / 2, 0.04, fixture_clearance_m=0.005)
    # across: the outer finger (bottom 1 cm below the TCP) is over the wall
    assert across == pytest.approx(WALL_TOP + 0.005 + 0.01)
    # along: the fingers stay inside; the palm is over the wall but 5.8 cm up; the floor decides
    assert along == pytest.approx(0.005 + 0.01)
    # in the middle of the bin only the floor matters
    assert lowest_tcp_height(hand, field, (0.0, 0.0), 0.0, 0.04) == pytest.approx(0.015)


def test_a_grasp_under_an_overhang_is_raised_by_what_the_palm_meets():
    heights = np.full((68, 68), np.nan)
    heights[30:38, 30:38] = 0.03                  # the object grasped, its top at 3 cm
    heights[52:56, 30:38] = 0.10                  # a tall neighbour 8 cm along +x, under the palm
    hand, field = _hand(), _field(heights)
    xy = (0.0, 0.0)
    need = lowest_tcp_height(hand, field, xy, 0.0, 0.05, surface_clearance_m=0.0)
    assert need == pytest.approx(0.10 - 0.058)    # the palm's underside on the neighbour's top
    # turned a quarter, the palm lies along y, away from the neighbour: only the floor is left
    assert lowest_tcp_height(hand, field, xy, np.pi / 2, 0.05) == pytest.approx(0.015)
    # the fingers coming down on the object itself (opening too small for a 4 cm object)
    assert lowest_tcp_height(hand, field, xy, np.pi / 2, 0.02) == pytest.approx(0.03 + 0.01)


def test_choose_executable_takes_the_next_best_and_the_yaw_that_clears():
    heights = np.full((68, 68), np.nan)
    heights[52:56, 30:38] = 0.10
    field = _field(heights)
    hand = _hand(camera=True)
    blocked = Grasp(np.array([0.0025, 0.0025, 0.03]), 0.0, 0.02, quality=0.9)   # the palm meets the neighbour
    free = Grasp(np.array([-0.05, -0.05, 0.03]), 0.0, 0.02, quality=0.8)
    choice = choose_executable([blocked, free], hand, field, _rule(0.015))
    assert choice.rank == 1 and choice.executable and choice.grasp is free and choice.raised_m == pytest.approx(0.005)
    # beside the +y wall with the finger axis along it, the camera block (+y of the palm at yaw 0)
    # would be over the wall: the other yaw (pi) puts it inside
    wall = Grasp(np.array([0.0, BIN_HALF - 0.03, 0.03]), 0.0, 0.02, quality=0.9)
    choice = choose_executable([wall], hand, _field(), _rule(0.015))
    assert choice.executable and choice.yaw_rad == pytest.approx(np.pi) and choice.raised_m == pytest.approx(0.005)
    # nothing executable: the best is returned, flagged; no candidates: None
    deep = choose_executable([blocked], hand, field, _rule(0.015))
    assert deep.rank == 0 and not deep.executable and deep.raised_m == pytest.approx(0.10 - 0.058 - 0.01)
    assert choose_executable([], hand, field, _rule(0.005)) is None


def test_the_choice_carries_both_yaws_the_tcp_target_and_the_opening_it_was_checked_at():
    """What the arm executes as it is: each yaw's raise at the chosen opening, computed once."""
    hand = _hand(camera=True)
    wall = Grasp(np.array([0.0, BIN_HALF - 0.03, 0.03]), 0.0, 0.02, quality=0.9)
    choice = choose_executable([wall], hand, _field(), _rule(0.015))
    np.testing.assert_array_equal(choice.tcp_xyz, wall.center_xyz - [0.0, 0.0, 0.02])
    assert choice.opening_m == pytest.approx(0.04)
    assert [o.yaw_rad for o in choice.yaws] == pytest.approx([0.0, np.pi])
    expected = yaw_options(hand, _field(), wall.center_xyz, choice.tcp_xyz[2], 0.0, choice.opening_m)
    assert choice.yaws == expected
    assert choice.yaws[0].raised_m > choice.yaws[1].raised_m  # the camera over the wall at yaw 0
    # with no field only the lowest TCP height counts
    floor_only = yaw_options(hand, None, wall.center_xyz, 0.004, 0.0, 0.04, min_tcp_height_m=0.01)
    assert [o.raised_m for o in floor_only] == pytest.approx([0.006, 0.006])


def test_many_grasps_at_once_give_each_grasps_numbers():
    heights = np.full((68, 68), np.nan)
    heights[30:38, 30:38] = 0.03
    heights[52:56, 30:38] = 0.10
    hand, field = _hand(camera=True), _field(heights)
    rng = np.random.default_rng(0)
    xy, angle, opening = rng.uniform(-0.14, 0.14, (40, 2)), rng.uniform(0, np.pi, 40), rng.uniform(0.01, 0.08, 40)
    many = lowest_tcp_heights(hand, field, xy, angle, opening, chunk=7)
    one = [lowest_tcp_height(hand, field, p, a, o) for p, a, o in zip(xy, angle, opening)]
    np.testing.assert_array_equal(many, one)


def test_grasp_heights_decides_as_choose_executable_does_one_by_one():
    heights = np.full((68, 68), np.nan)
    heights[30:38, 30:38] = 0.03
    heights[52:56, 30:38] = 0.10
    heights[10:20, 40:60] = 0.06
    hand, field, rule = _hand(camera=True), _field(heights), _rule(0.015)
    rng = np.random.default_rng(1)
    grasps = [Grasp(np.array([*rng.uniform(-0.14, 0.14, 2), rng.uniform(0.0, 0.1)]), float(rng.uniform(0, np.pi)),
                    float(rng.uniform(0.005, 0.07)), quality=0.5) for _ in range(60)]
    decided = grasp_heights(hand, field, np.array([g.center_xyz for g in grasps]),
                            np.array([g.angle_rad for g in grasps]), np.array([g.width_m for g in grasps]), rule)
    assert 0 < decided.executable.sum() < len(grasps)
    for k, grasp in enumerate(grasps):
        choice = choose_executable([grasp], hand, field, rule)
        assert choice.executable == decided.executable[k]
        assert choice.opening_m == decided.opening_m[k]
        assert choice.yaw_rad == decided.yaw_rad[k]
        assert choice.tcp_xyz[2] + choice.raised_m == pytest.approx(decided.tcp_z_m[k], abs=1e-12)


def test_a_blocked_opening_falls_back_to_the_full_one_a_step_at_a_time_or_not_at_all():
    """A 1 cm ridge on a 4 cm block: opened to its width plus 2 cm the fingers come down on the
    block; 1 cm wider at a time, the first opening that clears it is 5 cm; fully open, 8 cm."""
    heights = np.full((68, 68), np.nan)
    heights[30:38, 30:38] = 0.03
    hand, field = _hand(), _field(heights)
    args = (np.array([[0.0, 0.0, 0.03]]), np.array([0.0]), np.array([0.01]))

    def decide(fallback):
        return grasp_heights(hand, field, *args, replace(_rule(0.005), opening_fallback=fallback))

    full, steps, none = decide("full"), decide("steps"), decide("none")
    assert full.executable[0] and full.opening_m[0] == pytest.approx(0.08)
    assert steps.executable[0] and steps.opening_m[0] == pytest.approx(0.05)
    assert full.tcp_z_m[0] == steps.tcp_z_m[0] == pytest.approx(0.015)  # the floor's clearance over the 1 cm asked
    assert lowest_tcp_height(hand, field, (0.0, 0.0), 0.0, 0.04) > 0.015  # 4 cm: a finger on the block's edge
    assert not none.executable[0] and none.opening_m[0] == pytest.approx(0.03)
    assert none.tcp_z_m[0] == pytest.approx(0.03 + 0.01)  # the fingertips on the block's top
    with pytest.raises(ValueError, match=r"opening_fallback must be one of \['full', 'steps', 'none'\], got 'wide'"):
        decide("wide")


def test_the_execution_rules_defaults_are_the_configs():
    """The labels use ``ExecutionRule()``; the pick loop, the configs: they must not drift apart."""
    from omegaconf import OmegaConf

    root = Path(__file__).resolve().parents[2] / "conf"
    arm, experiment = OmegaConf.load(root / "arm/panda.yaml"), OmegaConf.load(root / "experiment/default.yaml")
    assert ExecutionRule() == ExecutionRule(experiment.grasp_depth_m, experiment.min_grip_depth_m,
                                            arm.grasp_width_margin_m, arm.max_opening_m, arm.min_tcp_height_m,
                                            arm.wall_clearance_m, arm.surface_parts, -arm.surface_give_m,
                                            arm.opening_fallback)


def test_a_shape_round_trips_through_its_file_and_thins_to_a_lower_bound(tmp_path):
    hand = _hand(camera=True)
    hand.save(tmp_path / "hand.npz")
    back = HandShape.load(tmp_path / "hand.npz")
    for name in ("rigid_xy", "rigid_dz", "finger_xy", "finger_dz", "finger_side"):
        np.testing.assert_array_equal(getattr(back, name), getattr(hand, name))
    assert back.reference_opening_m == hand.reference_opening_m
    thin = hand.subsample(5)
    assert thin.fingertip_dz == hand.fingertip_dz and len(thin.rigid_xy) < len(hand.rigid_xy)
    heights = np.full((68, 68), np.nan)
    heights[30:38, 30:60] = 0.07
    rng = np.random.default_rng(2)
    xy, angle = rng.uniform(-0.14, 0.14, (50, 2)), rng.uniform(0, np.pi, 50)
    full = lowest_tcp_heights(hand, _field(heights), xy, angle, 0.05)
    assert np.all(lowest_tcp_heights(thin, _field(heights), xy, angle, 0.05) <= full)
