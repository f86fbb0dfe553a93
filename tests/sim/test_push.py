"""A push frees a box from a corner: no grasp the hand can execute before, one after, and it picks."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from lone_box import box_vertices, squared_box
from scipy.spatial import Delaunay

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.arm.panda import PandaArm
from mvp_tasks.arm.push_planning import push_clearance_height
from mvp_tasks.datatypes import GridSpec
from mvp_tasks.interfaces import Grasp
from mvp_tasks.sensors.depth import IdealDepth

GRID = GridSpec()


@pytest.fixture(scope="module")
def env():
    env = gym.make("ClutterBin-v1", num_objects=1, num_adversarial=0, sensor=IdealDepth())
    yield env
    env.close()


def _into_corner(env) -> np.ndarray:
    """The lone box, turned square to the walls and slid into the (+x, +y) corner; its vertices once settled."""
    base = env.unwrapped
    pose = squared_box(env)
    shift = np.zeros(3)
    shift[:2] = base.BIN_INNER_M / 2 - 5e-4 - box_vertices(base)[:, :2].max(axis=0)
    base._set_pose(base.objects[0], list(pose[:3] + shift), list(pose[3:]))
    base.step_physics(100)
    return box_vertices(base)


def _seen(vertices: np.ndarray) -> np.ndarray:
    """The surface a camera above would see: the box's top over its footprint, the floor elsewhere."""
    xs, ys = GRID.cell_centers_m()
    cells = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    inside = Delaunay(vertices[:, :2]).find_simplex(cells) >= 0
    return np.where(inside, vertices[:, 2].max(), 0.0).reshape(GRID.shape)


def _candidates(vertices: np.ndarray) -> list[Grasp]:
    """Grasps across the box's two sides, at its centre, 1 cm below its top."""
    centre = 0.5 * (vertices.min(0) + vertices.max(0))
    centre[2] = vertices[:, 2].max()
    return [Grasp(centre, angle, float(np.ptp(vertices[:, axis])), quality=1.0) for axis, angle in ((0, 0.0),
                                                                                                 (1, np.pi / 2))]


def test_a_box_in_a_corner_is_pushed_out_and_then_picked(env):
    base = env.unwrapped
    half = base.BIN_INNER_M / 2
    v = _into_corner(env)
    assert np.all(half - v[:, :2].max(axis=0) < 0.003)  # it touches both walls
    arm = PandaArm(env=env, seed=0)
    arm.move_to_start()
    field = arm.height_field(_seen(v), GRID)
    before = arm.choose_grasp(_candidates(v), field, 0.01, 0.015)
    assert before is not None and not before.executable  # a finger or the palm would land on a wall

    push = arm.choose_push(field, _candidates(v)[0].center_xyz[:2], 0.08)
    assert push is not None and push.why == "corner"
    assert push.direction_xy == pytest.approx(np.array([-1.0, -1.0]) / np.sqrt(2))
    outcome = arm.push(push)
    assert outcome.status == "done" and outcome.touched, outcome.detail
    assert outcome.peak_fixture_force_n < arm.collision_force_n and outcome.sim_time_s > 0
    base.step_physics(50)
    moved = box_vertices(base)
    travel = 0.5 * (moved.min(0) + moved.max(0))[:2] - 0.5 * (v.min(0) + v.max(0))[:2]
    assert np.linalg.norm(travel) > 0.04 and np.dot(travel, push.direction_xy) > 0.9 * np.linalg.norm(travel)

    after = arm.choose_grasp(_candidates(moved), arm.height_field(_seen(moved), GRID), 0.01, 0.015)
    assert after is not None and after.executable
    arm.move_to_start()
    assert arm.execute(after).reason == "success"


def test_the_real_hand_clears_the_chosen_push_and_not_one_into_the_walls(env):
    v = _into_corner(env)
    arm = PandaArm(env=env, seed=0)
    field = arm.height_field(_seen(v), GRID)
    push = arm.choose_push(field, _candidates(v)[0].center_xyz[:2], 0.08)
    hand = arm.hand_shape
    for s in np.linspace(0.0, 1.0, 9):
        point = push.start_xy + s * (push.end_xy - push.start_xy)
        assert push_clearance_height(hand, field, point, push.yaw_rad, 0.0, arm.wall_clearance_m) <= push.tcp_z_m + 1e-9
    for into_wall in (np.array([1.0, 0.0]), np.array([0.0, 1.0])):  # the fingers would reach over a wall
        end = push.start_xy + 0.02 * into_wall
        needs = min(push_clearance_height(hand, field, end, yaw, 0.0, arm.wall_clearance_m)
                    for yaw in (push.yaw_rad, push.yaw_rad + np.pi / 2))
        assert needs > push.tcp_z_m + 0.01
