"""Grasp execution where the objects are: beside the walls, with the hand's real geometry.

And the pick loop's diagnostics: the oracle detector's maps, the judge's fields.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from lone_box import box_vertices, squared_box

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.arm.panda import PandaArm
from mvp_tasks.interfaces import Grasp
from mvp_tasks.sensors.depth import IdealDepth


@pytest.fixture(scope="module")
def env():
    env = gym.make("ClutterBin-v1", num_objects=1, num_adversarial=0, sensor=IdealDepth())
    yield env
    env.close()


def _against_wall(env, axis: int, sign: int) -> np.ndarray:
    """Reset to the lone box and slide it, as it lies, until it touches the wall at ``sign`` along
    world ``axis``, centred along the wall; returns its vertices in the world once settled."""
    base = env.unwrapped
    pose = squared_box(env)
    v = box_vertices(base)
    shift = np.zeros(3)
    edge = v[:, axis].max() if sign > 0 else v[:, axis].min()
    shift[axis] = sign * (base.BIN_INNER_M / 2 - 5e-4) - edge
    other = 1 - axis
    shift[other] = -0.5 * (v[:, other].max() + v[:, other].min())
    base._set_pose(base.objects[0], list(pose[:3] + shift), list(pose[3:]))
    base.step_physics(100)
    return box_vertices(base)


@pytest.mark.parametrize(("axis", "sign"), [(0, 1), (1, -1), (1, 1)], ids=["+x wall", "-y wall", "+y wall"])
def test_a_lone_box_touching_a_wall_is_picked_at_either_yaw(env, axis, sign):
    """Finger axis along the wall. The arm's own choice succeeds; each of the two equivalent yaws
    (camera toward the wall or away) succeeds wherever joint 7's limits let IK reach it, and at
    least one does; no attempt strikes a fixture."""
    half = env.unwrapped.BIN_INNER_M / 2
    along = 1 - axis  # the finger axis runs along the wall
    angle = np.pi / 2 if along == 1 else 0.0
    outcomes = {}
    for yaw in (None, angle, angle + np.pi):
        v = _against_wall(env, axis, sign)
        assert abs(half - sign * (v[:, axis].max() if sign > 0 else v[:, axis].min())) < 0.003  # it touches
        centre = 0.5 * (v.min(0) + v.max(0))
        grasp = Grasp(np.array([centre[0], centre[1], v[:, 2].max() - 0.02]), angle, float(np.ptp(v[:, along])),
                      quality=1.0)
        arm = PandaArm(env=env, seed=0)
        arm.move_to_start()
        outcome = arm.execute_grasp(grasp, yaw_rad=yaw)
        assert outcome.peak_fixture_force_n < arm.collision_force_n, (yaw, outcome.detail)
        outcomes[yaw] = outcome.reason
    assert outcomes[None] == "success", outcomes
    forced = [outcomes[angle], outcomes[angle + np.pi]]
    assert all(r in ("success", "unreachable") for r in forced) and "success" in forced, outcomes


def test_a_grasp_across_a_wall_is_raised_over_it_and_not_struck(env):
    """Finger axis toward the wall: the outer finger would land on the wall; the arm raises the
    hand over it (and the pick loop would not choose this grasp), but it never strikes it."""
    v = _against_wall(env, 0, 1)
    centre = 0.5 * (v.min(0) + v.max(0))
    grasp = Grasp(np.array([centre[0], centre[1], v[:, 2].max() - 0.02]), 0.0, float(np.ptp(v[:, 0])), quality=1.0)
    arm = PandaArm(env=env, seed=0)
    arm.move_to_start()
    outcome = arm.execute_grasp(grasp)
    assert outcome.reason != "collision" and outcome.peak_fixture_force_n < arm.collision_force_n
    assert outcome.depth_raised_m > 0.03
    hand = arm.hand_shape
    need = arm.lowest_tcp_height(0.0, centre[:2], arm.opening_for(grasp))
    assert need == pytest.approx(env.unwrapped.BIN_WALL_HEIGHT_M + arm.wall_clearance_m - hand.finger_dz.min(),
                                 abs=1e-6)


@pytest.mark.parametrize("retreat", [True, False])
def test_the_delivery_is_judged_after_the_hand_retreats_from_the_drop_bin(env, retreat):
    """With ``retreat_after_release`` the hand backs up to the transport height before the delivery
    is judged (an object still on a finger would go up with it); without, it is judged where the
    fingers opened. The box lies in the drop bin either way."""
    pose = squared_box(env)
    v = box_vertices(env.unwrapped)
    centre = 0.5 * (v.min(0) + v.max(0))
    grasp = Grasp(np.array([centre[0], centre[1], v[:, 2].max() - 0.02]), 0.0, float(np.ptp(v[:, 1])), quality=1.0)
    arm = PandaArm(env=env, seed=0, retreat_after_release=retreat)
    arm.move_to_start()
    outcome = arm.execute_grasp(grasp, yaw_rad=0.0)
    assert outcome.reason == "success" and env.unwrapped.is_in_drop_bin(0), (outcome.detail, pose)
    tcp_z = arm.tcp_xyz[2]
    assert tcp_z == pytest.approx(arm.lift_height_m if retreat else arm.release_height_m, abs=0.01)


@pytest.mark.parametrize("before", [True, False])
def test_the_fingers_take_the_grasps_opening_before_the_approach_when_asked(env, before):
    """With ``open_before_approach`` the fingers are at the grasp's opening all the way to the
    pre-grasp (the authors' code); without, fully open until they get there. It picks either way."""
    squared_box(env)
    v = box_vertices(env.unwrapped)
    centre = 0.5 * (v.min(0) + v.max(0))
    grasp = Grasp(np.array([centre[0], centre[1], v[:, 2].max() - 0.02]), 0.0, float(np.ptp(v[:, 1])), quality=1.0)
    arm = PandaArm(env=env, seed=0, open_before_approach=before)
    arm.move_to_start()
    run, openings = arm._run, []

    def watched(timed, *args, **kwargs):  # the first timed motion is the one to the pre-grasp
        openings.append(arm.opening_m)
        return run(timed, *args, **kwargs)

    arm._run = watched
    outcome = arm.execute_grasp(grasp, yaw_rad=0.0)
    assert outcome.reason == "success", outcome.detail
    asked = arm.opening_for(grasp)
    assert openings[0] == pytest.approx(asked if before else arm.max_opening_m, abs=0.003)


# ----------------------------------------------------------------------------- the oracle and the judge


def test_the_oracle_maps_peak_on_objects_not_on_the_floor():
    from mvp_tasks.experiment.observation import to_world
    from mvp_tasks.perception.oracle import OracleGraspPredictor
    from mvp_tasks.tasks import read_wrist_frame
    from mvp_tasks.tasks.ground_truth import SceneGroundTruth

    env = gym.make("ClutterBin-v1", num_objects=8, sensor=IdealDepth(width=300, height=300, fov_y_deg=38.2166))
    try:
        env.reset(seed=3)
        truth = SceneGroundTruth(env)
        oracle = OracleGraspPredictor(ground_truth=truth)
        PandaArm(env=env, seed=0).move_to_start()
        frame = read_wrist_frame(env)
        maps = oracle.predict(frame.depth_m, frame.K)
        assert len(truth.grasps()) > 0
        peak = maps.quality == maps.quality.max()
        assert maps.quality.max() == 1.0 and 50 < peak.sum() < 0.5 * peak.size
        obs = to_world(frame, maps)
        points = obs.points_xyz[peak.reshape(-1)]
        under = [truth.object_under(p[:2]) for p in points[::5]]
        assert np.mean([u is not None for u in under]) > 0.95        # on an object ...
        assert np.mean(points[:, 2] > 0.005) > 0.95                  # ... not on the floor
        assert set(u for u in under if u is not None) <= set(truth.grasps().object_index.tolist())
        # the widths are the ground truth's, in metres once deprojected
        assert 0.002 <= np.median(obs.width_m[peak.reshape(-1)]) <= 0.08
        assert truth.recomputations == 1  # one label pass per state of the pile
        oracle.predict(frame.depth_m, frame.K)
        assert truth.recomputations == 1
    finally:
        env.close()


def test_judged_attempts_say_why_they_ended(tmp_path):
    from hydra import compose, initialize_config_dir

    from mvp_tasks.experiment.app import run
    from mvp_tasks.experiment.results import read_results

    root = Path(__file__).resolve().parents[2]
    with initialize_config_dir(config_dir=str(root / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["task.num_objects=3", "experiment.piles=1", "experiment.max_attempts=3",
                                           "perception=oracle", "controller=single_view", "map=default", "sensor=d435_crop",
                                           "experiment.judge_grasps=true", f"output_dir={tmp_path}"])
    run(cfg)
    records = [r for r in read_results(tmp_path / "results.jsonl") if r["reason"] != "no_grasp"]
    assert records
    types = {"wall_margin_m": float, "raised_m": float, "phase": str, "candidate_rank": int, "executable": bool,
             "opening_m": float, "grasp_observations": int, "peak_fixture_force_n": float, "detail": str,
             "grasp_valid": bool, "ground_truth_grasps": int, "ground_truth_objects": int}
    for r in records:
        for field, kind in types.items():
            assert isinstance(r[field], kind), (field, r[field])
        for field in ("target_object", "held_object", "struck_link", "struck_fixture"):
            assert r[field] is None or isinstance(r[field], str), (field, r[field])
        assert (r["struck_link"] is None) == (r["reason"] != "collision")
        assert r["grasp_observations"] >= 5 and 0 < r["opening_m"] <= 0.08
    assert any(r["success"] and r["grasp_valid"] and r["held_object"] == r["target_object"] for r in records)
