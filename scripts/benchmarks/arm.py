"""Arm figures on a 20-object pile (physics only, nothing rendered).

- ``reach_wall_per_sim_s``: wall seconds per simulated second of a 0.5 m -> 0.2 m reach at
  0.1 m/s through ``PandaArm.follow`` (IK + 10 physics steps per 0.1 s; target <= 0.2);
- ``follow_step_ms``: one such 0.1 s step; ``camera_ik_us``: the differential-IK solve in it;
- ``execute_grasp_s``: wall time of one ``execute_grasp`` on the pile's topmost object
  (through the drop, whatever the outcome), with its simulated seconds and the outcomes;
- ``toppra_descent_ms``: timing one 5 cm descent path with toppra.
"""

from __future__ import annotations

import time
from collections import Counter

import gymnasium as gym
import numpy as np
from scipy.spatial.transform import Rotation

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.arm.panda import PandaArm
from mvp_tasks.interfaces import Grasp
from mvp_tasks.sensors.depth import IdealDepth

from .timing import median_s


def _top_object_grasp(base) -> Grasp:
    """Across the narrowest horizontal extent of the highest object, through its centre."""
    poses = base.object_poses()
    i = int(np.argmax(poses[:, 2]))
    R = Rotation.from_quat(poses[i, [4, 5, 6, 3]]).as_matrix()
    xy = base.object_models[i].visual.vertices @ R.T[:, :2]
    theta = np.linspace(0, np.pi, 90, endpoint=False)
    widths = np.ptp(xy @ np.stack([np.cos(theta), np.sin(theta)]), axis=0)
    k = int(np.argmin(widths))
    return Grasp(poses[i, :3], theta[k], widths[k], quality=1.0)


def run(repeats: int) -> dict:
    env = gym.make("ClutterBin-v1", num_objects=20, sensor=IdealDepth())
    base = env.unwrapped
    arm = PandaArm(env=env, seed=0)
    env.reset(seed=0)  # warm the caches
    ratios, steps_s, grasp_s, grasp_sim_s, reasons = [], [], [], [], Counter()
    for seed in range(1, repeats + 1):
        env.reset(seed=seed)
        arm.move_to_start()
        start = time.perf_counter()
        n = 0
        while not arm.reach_done:
            arm.follow([0.0, 0.0, -arm.speed_mps])
            n += 1
        wall = time.perf_counter() - start
        ratios.append(wall / arm.sim_time_s)
        steps_s.append(wall / n)
        grasp = _top_object_grasp(base)
        before = arm.sim_time_s
        start = time.perf_counter()
        outcome = arm.execute_grasp(grasp)
        grasp_s.append(time.perf_counter() - start)
        grasp_sim_s.append(outcome.sim_time_s - before + outcome.transport_time_s)
        reasons[outcome.reason] += 1

    # the IK of one 1 cm step, and timing a 5 cm descent, off the simulator
    env.reset(seed=0)
    arm.move_to_start()
    ik = arm._ik_camera
    q = arm._q_full(arm._q_cmd)
    target = ik.forward(q)
    target[2, 3] -= 0.01
    ik_s = median_s(lambda: ik.solve(target, q, max_iterations=20), max(repeats, 50))
    down = np.linspace(q[:7], ik.solve(target, q).q[:7], 6)
    toppra_s = median_s(lambda: arm._time(down), max(repeats, 10))
    env.close()
    return {
        "reach_wall_per_sim_s (target <= 0.2)": float(np.median(ratios)),
        "follow_step_ms": float(np.median(steps_s)) * 1e3,
        "camera_ik_us": ik_s * 1e6,
        "execute_grasp_s": float(np.median(grasp_s)),
        "execute_grasp_sim_s": float(np.median(grasp_sim_s)),
        "execute_grasp_outcomes": dict(reasons),
        "toppra_descent_ms": toppra_s * 1e3,
    }
