"""Every object of a pile accounted for: in the bin, delivered, on the robot, or out of both and where."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.fates import fate_changes, fate_counts, fate_moves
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
    assert base.is_in_drop_bin(1) and not base.is_in_drop_bin(0) and not base.is_in_drop_bin(2)
    assert fate_changes(before, after) == ([names[1]], {names[0]: "floor"})
    assert fate_moves(before, after) == {names[0]: ("in_bin", "floor"), names[1]: ("in_bin", "delivered")}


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


def test_an_object_hanging_on_the_fingers_is_carried_and_not_part_of_the_pile(env):
    """The ground truth leaves out what the robot alone holds up: its grasps are no grasps of the
    pile, and it moves with every step of the hand (a recomputation a frame)."""
    from mvp_tasks.tasks.ground_truth import SceneGroundTruth

    env.reset(seed=3)
    base = env.unwrapped
    truth = SceneGroundTruth(env)
    assert base.objects_carried_by_robot() == frozenset()
    everyone = set(truth._current()["keep"])
    finger = base.agent.robot.links_map["panda_leftfinger"].pose.p[0].cpu().numpy()
    _place(base, 1, finger)  # in the air, inside the finger: only the robot touches it
    base.step_physics(1)
    assert base.objects_carried_by_robot() == frozenset({1}) and 1 in base.objects_on_robot()
    assert set(truth._current()["keep"]) == everyone - {1}
    assert 1 not in set(truth.grasps().object_index.tolist())


def test_objects_removed_while_the_pile_settled_are_not_the_piles(env):
    env.reset(seed=3)
    base = env.unwrapped
    _place(base, 2, base._park_xyz(2))
    fates = base.object_fates()
    assert base.object_name(2) not in fates and len(fates) == 3
    assert np.all(np.asarray(list(fates.values())) == "in_bin")


def _bounds(base, index: int) -> tuple[np.ndarray, np.ndarray]:
    from mvp_tasks.perception.train.solids import pose_matrix

    pose = base.object_poses()[index].astype(np.float64)
    world = base.object_models[index].visual.vertices @ pose_matrix(pose)[:3, :3].T + pose[:3]
    return world.min(axis=0), world.max(axis=0)


def test_objects_left_in_the_bin_are_told_apart_by_how_they_lie(env):
    env.reset(seed=3)  # a ring, a flat extrusion, a capsule and a bowl
    base = env.unwrapped
    names = [base.object_name(i) for i in range(4)]
    assert "bowl" in names[3] and "extrusion" in names[1]
    half = base.BIN_INNER_M / 2
    for i, xy in ((0, (-0.07, -0.07)), (1, (-0.07, 0.07)), (2, (0.07, -0.07)), (3, (0.03, 0.03))):
        _place(base, i, (*xy, 0.10))
    base.step_physics(200)
    lo, hi = _bounds(base, 0)  # slide the ring, as it lies, into the +x +y corner, 4 mm off both walls
    pose = base.object_poses()[0]
    base._set_pose(base.objects[0], [pose[0] + half - 0.004 - hi[0], pose[1] + half - 0.004 - hi[1], pose[2]],
                   pose[3:])
    bowl = base.object_poses()[3]
    _place(base, 1, (bowl[0], bowl[1], float(_bounds(base, 3)[1][2]) + 0.03))  # the extrusion into the bowl
    base.step_physics(200)
    lies = base.object_lies()
    assert lies[names[0]] == "corner"
    assert _bounds(base, 1)[0][2] > 0.005  # the extrusion lies in the bowl, off the floor
    assert lies[names[3]] == "under" and lies[names[1]] == "on_another"
    assert lies[names[2]] == "free"
