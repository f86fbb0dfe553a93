"""Every object of a pile accounted for: in the bin, delivered, on the robot, or out of both and where."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.fates import fate_changes, fate_counts
from mvp_tasks.sensors.depth import IdealDepth


@pytest.fixture(scope="module")
def env():
    env = gym.make("ClutterBin-v1", num_objects=4, num_adversarial=2, sensor=IdealDepth())
    yield env
    env.close()


def _place(base, index: int, xyz) -> None:
    base._set_pose(base.objects[index], list(xyz), [1, 0, 0, 0])


def test_a_knocked_out_object_is_on_the_floor_and_the_counts_add_up(env):
    env.reset(seed=3)
    base = env.unwrapped
    names = [base.object_name(i) for i in range(4)]
    before = base.object_fates()
    assert set(before.values()) == {"in_bin"} and list(before) == names
    _place(base, 0, (0.35, -0.30, 0.05))  # beyond the pick bin, away from the drop bin: knocked out
    _place(base, 1, (0.0, 0.42, 0.06))  # into the drop bin
    base.step_physics(150)
    after = base.object_fates()
    assert after[names[0]] == "floor" and after[names[1]] == "delivered"
    assert after[names[2]] == after[names[3]] == "in_bin"
    counts = fate_counts(after)
    assert sum(counts.values()) == 4 and counts["in_bin"] == 2
    assert base.count_objects_in_bin() == 2 and base.count_objects_in_drop_bin() == 1
    assert fate_changes(before, after) == ([names[1]], {names[0]: "floor"})


def test_an_object_on_a_wall_top_and_one_touching_the_robot(env):
    env.reset(seed=3)
    base = env.unwrapped
    names = [base.object_name(i) for i in range(4)]
    # over the +x wall's top: outside the bin's inside, on its rim
    _place(base, 0, (base.BIN_INNER_M / 2 + 0.012, 0.0, base.BIN_WALL_HEIGHT_M + 0.03))
    finger = base.agent.robot.links_map["panda_leftfinger"].pose.p[0].cpu().numpy()
    _place(base, 1, finger)  # inside the finger: in contact with it
    base.step_physics(1)
    assert 1 in base.objects_on_robot() and 0 not in base.objects_on_robot()
    fates = base.object_fates()
    assert fates[names[0]] == "pick_bin_wall" and fates[names[1]] == "on_robot"


def test_objects_removed_while_the_pile_settled_are_not_the_piles(env):
    env.reset(seed=3)
    base = env.unwrapped
    _place(base, 2, base._park_xyz(2))
    fates = base.object_fates()
    assert base.object_name(2) not in fates and len(fates) == 3
    assert np.all(np.asarray(list(fates.values())) == "in_bin")
