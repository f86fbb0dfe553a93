"""The arm in ClutterBin-v1 on the CPU simulator: tracking, timing, single-object grasps, failures."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from omegaconf import OmegaConf
from scipy.spatial.transform import Rotation

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.arm.clearance import HandShape
from mvp_tasks.arm.panda import PandaArm
from mvp_tasks.interfaces import Grasp
from mvp_tasks.sensors.depth import IdealDepth

CONF = Path(__file__).resolve().parents[2] / "conf" / "arm" / "panda.yaml"
PRIMITIVES = ("box", "cylinder", "sphere", "capsule", "ellipsoid")


@pytest.fixture(scope="module")
def env():
    env = gym.make("ClutterBin-v1", num_objects=1, num_adversarial=0, sensor=IdealDepth())
    env.reset(seed=0)
    yield env
    env.close()


@pytest.fixture()
def arm(env):
    return PandaArm(env=env, seed=0)


def _reach(arm: PandaArm) -> None:
    arm.move_to_start()
    for _ in range(40):
        if arm.reach_done:
            return
        assert arm.follow([0.0, 0.0, -arm.speed_mps])
    raise AssertionError("the reach did not end")


def _angle_error_rad(a: float, b: float) -> float:
    """Distance between two axis directions (pi-periodic)."""
    return float(abs(np.angle(np.exp(2j * (a - b)))) / 2)


def test_the_committed_hand_shape_is_the_robots(env, arm):
    """The labels read the hand from ``arm/panda_hand.npz``; it must be the simulated Panda's. After
    a change to the robot: ``arm.hand_shape.save(mvp_tasks.arm.clearance.PANDA_HAND_FILE)``."""
    committed = HandShape.load()
    for opening in (0.02, 0.05, 0.08):
        for angle in (0.0, 0.7):
            xy, dz = arm.hand_shape.footprint(angle, opening)
            xy_file, dz_file = committed.footprint(angle, opening)
            np.testing.assert_allclose(xy_file, xy, atol=1e-6)
            np.testing.assert_allclose(dz_file, dz, atol=1e-6)


# ----------------------------------------------------------------------------- reaching


def test_straight_reach_tracks_the_commanded_line_and_takes_three_seconds(env, arm):
    env.reset(seed=0)
    arm.move_to_start()
    start = arm.camera_target_xyz
    assert arm.sim_time_s == 0.0 and start[2] == pytest.approx(0.5)
    arm.trace = []
    steps = 0
    while not arm.reach_done:
        assert arm.follow([0.0, 0.0, -0.1], dt_s=0.1)
        steps += 1
    assert arm.sim_time_s == pytest.approx(3.0, abs=0.1)
    assert steps == 30
    t = np.array([s[0] for s in arm.trace])
    camera = np.array([s[1] for s in arm.trace])
    commanded = start + np.outer(np.clip(t, 0, 3.0), [0.0, 0.0, -0.1])
    assert np.max(np.linalg.norm(camera - commanded, axis=1)) < 0.005
    assert np.max(np.linalg.norm(camera[:, :2] - start[:2], axis=1)) < 0.005
    assert arm.camera_xyz[2] == pytest.approx(0.2, abs=0.005)
    down = env.unwrapped.agent.robot.links_map["camera_link"].pose.to_transformation_matrix()[0, :3, 0]
    assert float(down.numpy() @ [0, 0, -1]) > np.cos(np.deg2rad(1.0))


def test_start_is_seeded_jittered_and_restarts_the_clock(env):
    env.reset(seed=0)
    starts = []
    for seed, law in ((3, "normal"), (3, "normal"), (4, "normal"), (3, "uniform")):
        arm = PandaArm(env=env, seed=seed, start_jitter=law)
        arm.move_to_start()
        assert arm.sim_time_s == 0.0
        starts.append(arm.camera_target_xyz)
        # the authors' N(0, 5 cm) per axis (seed 3 draws (+10.2, -12.8) cm) inside the 15 cm workspace
        expected = np.random.default_rng(seed).normal(0.0, 0.05, 2) if law == "normal" else \
            np.random.default_rng(seed).uniform(-0.05, 0.05, 2)
        np.testing.assert_allclose(starts[-1], [*np.clip(expected, -0.15, 0.15), 0.5], atol=1e-9)
        assert np.linalg.norm(arm.camera_xyz - starts[-1]) < 0.002
    assert np.array_equal(starts[0], starts[1]) and not np.array_equal(starts[0], starts[2])
    with pytest.raises(ValueError, match=r"arm.start_jitter must be one of \['normal', 'uniform'\], got 'box'"):
        PandaArm(start_jitter="box")
    with pytest.raises(ValueError, match=r"arm.opening_fallback must be one of \['full', 'steps', 'none'\], got 'wide'"):
        PandaArm(opening_fallback="wide")


def test_a_step_it_cannot_follow_holds_still_and_says_why(env, arm):
    env.reset(seed=0)
    arm.move_to_start()
    before, clock = arm.camera_xyz, arm.sim_time_s
    result = arm.follow([50.0, 50.0, 0.0])  # clipped to the workspace corner: far too fast
    assert not result.followed and result.reason == "velocity_limit" and result.clipped
    assert arm.sim_time_s == pytest.approx(clock + 0.1, abs=1e-12)
    assert np.linalg.norm(arm.camera_xyz - before) < 0.002
    # it goes on normally afterwards, turning about the vertical as asked
    for _ in range(5):
        assert arm.follow([0.05, 0.0, -0.05], yaw_rate_radps=0.5)
    assert np.linalg.norm(arm.camera_xyz - arm.camera_target_xyz) < 0.005
    with pytest.raises(ValueError, match="dt_s"):
        arm.follow([0, 0, -0.1], dt_s=0.015)


# ----------------------------------------------------------------------------- grasping


def _antipodal_grasp(env, arm: PandaArm) -> Grasp:
    """Through the object's centre, across its narrowest horizontal extent (ties: the wall-friendliest)."""
    base = env.unwrapped
    pose = base.object_poses()[0]
    R = Rotation.from_quat(pose[[4, 5, 6, 3]]).as_matrix()
    xy = base.object_models[0].visual.vertices @ R.T[:, :2] + pose[:2]
    theta = np.linspace(0, np.pi, 180, endpoint=False)
    widths = np.ptp(xy @ np.stack([np.cos(theta), np.sin(theta)]), axis=0)
    ties = np.flatnonzero(widths <= widths.min() + 0.002)
    raise_m = [min(arm.lowest_tcp_height(theta[i] + k * np.pi, pose[:2], widths[i] + arm.grasp_width_margin_m)
                   for k in (0, 1)) for i in ties]
    best = ties[int(np.argmin(raise_m))]
    return Grasp(pose[:3], theta[best], widths[best], quality=1.0)


@pytest.fixture(scope="module")
def single_object_attempts(env):
    """Ten seeds of one household primitive alone in the bin, where it landed, grasped at its antipodal axis."""
    arm = PandaArm(env=env, seed=0)
    attempts = []
    for seed in range(40):
        env.reset(seed=seed)
        base = env.unwrapped
        if base.object_models[0].name.split("_")[1] not in PRIMITIVES:
            continue
        _reach(arm)
        grasp = _antipodal_grasp(env, arm)
        in_bin = base.count_objects_in_bin()
        outcome = arm.execute_grasp(grasp)
        attempts.append(dict(seed=seed, name=base.object_models[0].name, grasp=grasp, outcome=outcome,
                             timed=dict(arm.timed_paths), in_bin_before=in_bin, in_bin_after=base.count_objects_in_bin(),
                             limits=(arm.velocity_limits_radps, arm.acceleration_limits_radps2)))
        if len(attempts) == 10:
            return attempts
    raise AssertionError("fewer than ten primitives in seeds 0-39")


def test_single_primitives_are_grasped_in_at_least_nine_of_ten_seeds(single_object_attempts):
    results = [(a["name"], a["outcome"].reason) for a in single_object_attempts]
    assert sum(a["outcome"].success for a in single_object_attempts) >= 9, results
    for a in single_object_attempts:
        o = a["outcome"]
        assert o.sim_time_s > 3.0 and o.transport_time_s > 0.0
        if o.success:
            assert o.object_index == 0 and a["in_bin_after"] == a["in_bin_before"] - 1
            assert o.opening_m == pytest.approx(a["grasp"].width_m, abs=0.01)  # the fingers stop on it


def test_the_timed_descent_respects_the_joint_limits_at_every_sample(single_object_attempts):
    for a in single_object_attempts:
        v_max, a_max = a["limits"]
        for phase in ("pregrasp", "descent"):
            timed = a["timed"][phase]
            assert len(timed) > 2 and np.allclose(np.diff(timed.t), timed.dt_s)
            assert np.all(np.abs(timed.qd) <= v_max * (1 + 1e-6)), phase
            assert np.all(np.abs(timed.qdd) <= a_max * (1 + 1e-6)), phase
            assert np.all(timed.qd[0] == 0) and np.all(timed.qd[-1] == 0)


def test_the_fingers_close_along_the_grasp_angle(single_object_attempts):
    """Top-down, the hand's yaw turns opposite to joint 7; the fingers must still match the grasp."""
    angles = [a["grasp"].angle_rad for a in single_object_attempts]
    assert np.ptp(angles) > 1.0  # a spread of angles, both sides of pi/2
    for a in single_object_attempts:
        assert _angle_error_rad(a["outcome"].finger_angle_rad, a["grasp"].angle_rad) < np.deg2rad(3)


# ----------------------------------------------------------------------------- failures


def test_an_unreachable_grasp_returns_unreachable_without_moving(env, arm):
    env.reset(seed=0)
    _reach(arm)
    camera, clock = arm.camera_xyz, arm.sim_time_s
    outcome = arm.execute_grasp(Grasp([1.5, 0.0, 0.05], 0.3, 0.04, quality=1.0))
    assert outcome.reason == "unreachable" and not outcome.success
    assert outcome.sim_time_s == pytest.approx(clock) and np.linalg.norm(arm.camera_xyz - camera) < 1e-3


@pytest.mark.parametrize("angle_rad", [0.3, 2.0])
def test_closing_on_empty_space_returns_missed(env, arm, angle_rad):
    env.reset(seed=0)
    obj_xy = env.unwrapped.object_poses()[0][:2]
    target = -0.04 * np.sign(obj_xy)  # the quadrant opposite the object
    _reach(arm)
    outcome = arm.execute_grasp(Grasp([target[0], target[1], 0.03], angle_rad, 0.04, quality=1.0))
    assert outcome.reason == "missed" and outcome.object_index is None
    assert outcome.opening_m < 0.002 and outcome.sim_time_s > 3.0
    assert _angle_error_rad(outcome.finger_angle_rad, angle_rad) < np.deg2rad(3)
    assert env.unwrapped.count_objects_in_bin() == 1


def test_driving_into_the_floor_is_a_collision_not_an_exception(env):
    env.reset(seed=0)
    arm = PandaArm(env=env, seed=0, min_tcp_height_m=1e-3, avoid_walls=False)
    _reach(arm)
    obj_xy = env.unwrapped.object_poses()[0][:2]
    target = -0.04 * np.sign(obj_xy)
    outcome = arm.execute_grasp(Grasp([target[0], target[1], -0.03], 0.0, 0.04, quality=1.0))
    assert outcome.reason == "collision" and outcome.peak_fixture_force_n > arm.collision_force_n
    assert arm.tcp_xyz[2] > 0.1  # it backed off


def test_the_hydra_config_instantiates_with_the_env(env):
    from hydra.utils import instantiate

    arm = instantiate(OmegaConf.load(CONF), env=env)
    assert isinstance(arm, PandaArm) and arm.speed_mps == 0.1 and arm.z_min_m == 0.2
    env.reset(seed=1)
    arm.move_to_start()
    assert arm.camera_xyz[2] == pytest.approx(0.5, abs=0.002)


def test_the_wrist_turns_toward_a_grasp_angle_while_reaching(env, arm):
    """The authors' controller turns the wrist toward the best grasp's angle during the reach
    (experiment.align_wrist): the yaw rate is the wrapped error, capped at 0.5 rad/s."""
    env.reset(seed=0)
    arm.move_to_start(np.array([0.0, 0.0, 0.5]))
    start = arm.hand_yaw_rad
    target = float(np.mod(start + 1.2, np.pi))
    assert arm.yaw_rate_toward(target) == pytest.approx(0.5)            # capped
    assert arm.yaw_rate_toward(target + np.pi) == pytest.approx(0.5)    # the symmetric gripper's twin
    assert arm.yaw_rate_toward(start - 0.2) == pytest.approx(-0.2, abs=1e-6)
    for _ in range(58):  # 5.8 s down to 0.21 m: 1.4 s capped, then the error decays as exp(-t)
        assert arm.follow([0.0, 0.0, -0.05], arm.yaw_rate_toward(target))
    error = np.mod(arm.hand_yaw_rad - target + np.pi / 2, np.pi) - np.pi / 2
    assert abs(error) < 0.02


def test_the_panda_and_the_task_meet_the_pick_loops_contracts(env, arm):
    from mvp_tasks.interfaces import PickBins, PickingArm

    assert isinstance(arm, PickingArm) and not isinstance(object(), PickingArm)
    assert isinstance(env.unwrapped, PickBins)


@pytest.mark.parametrize("approach_speed_mps", [0.1, None])
def test_the_approach_from_the_single_view_moves_at_the_reach_speed(env, approach_speed_mps):
    """Single view's move from its view at 0.5 m to the pre-grasp keeps to Table I's 0.1 m/s, as
    every controller's approach does; None leaves it to the joint limits (faster)."""
    env.reset(seed=0)
    arm = PandaArm(env=env, seed=0, start_jitter_m=0.0, approach_speed_mps=approach_speed_mps)
    arm.move_to_start()
    obj_xy = env.unwrapped.object_poses()[0][:2]
    target = -0.04 * np.sign(obj_xy)
    tcp_start = arm.tcp_xyz
    arm.execute_grasp(Grasp([target[0], target[1], 0.03], 0.3, 0.04, quality=1.0))
    approach = arm.timed_paths["pregrasp"]
    peak = arm.peak_tcp_speed_mps(approach)
    distance = np.linalg.norm(np.array([target[0], target[1], 0.03 + arm.pregrasp_height_m]) - tcp_start)
    if approach_speed_mps is None:
        assert peak > 0.15
    else:
        assert peak <= 0.1 * (1 + 1e-3)
        assert approach.duration_s >= distance / 0.1  # about 3 s for the 0.3 m down to the pre-grasp
