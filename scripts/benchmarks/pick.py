"""End-to-end figures of the pick loop: render, perception, map, policy and physics together.

- ``mvp_reach_wall_per_sim_s``: wall seconds per simulated second of MVP reaches (the
  target: <= 0.25 on a 2-core machine), with the per-step split between its stages;
- ``pile_20_objects_wall_s``: one 20-object pile of MVP (gamma 0.1) to its end, with its
  attempts and successes. With no shipped GG-CNN checkpoint the network's weights are
  random (same cost, meaningless grasps), and the figure says so.

``MVP_BENCH_OVERRIDES="experiment.torch_threads=2"`` passes config overrides.
"""

from __future__ import annotations

import os
import time
from collections import defaultdict

import numpy as np
import torch
from hydra import compose, initialize_config_dir

from mvp_tasks.experiment.app import build
from mvp_tasks.experiment.observation import to_world
from mvp_tasks.experiment.pick_loop import run_pile
from mvp_tasks.perception.ggcnn import GGCNNPredictor
from mvp_tasks.perception.networks import NETWORKS
from mvp_tasks.perception.weights import DEFAULT_NETWORK, default_weights_path

from .timing import CONF_DIR


def _world(num_objects: int):
    trained = default_weights_path(DEFAULT_NETWORK).is_file()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=[f"task.num_objects={num_objects}", "output_dir=/tmp/mvp_bench",
                                           *os.environ.get("MVP_BENCH_OVERRIDES", "").split()])
    torch.manual_seed(0)
    predictor = None if trained else GGCNNPredictor.from_network(NETWORKS[DEFAULT_NETWORK]())
    world, settings = build(cfg, predictor=predictor)
    return world, settings, trained


def _timed_reach(world, stages: dict) -> tuple[float, float]:
    """One MVP reach with each stage timed; returns (wall s, simulated s)."""
    arm, grid, policy = world.arm, world.grasp_map, world.policy
    grid.reset()
    arm.move_to_start()
    policy.reset(arm.camera_xyz)
    start_wall, start_sim = time.perf_counter(), arm.sim_time_s
    while True:
        t0 = time.perf_counter()
        frame = world.camera.read_wrist_frame()
        t1 = time.perf_counter()
        maps = world.predictor.predict(frame.depth_m, frame.K)
        t2 = time.perf_counter()
        obs = to_world(frame, maps)
        grid.add_observation(obs.points_xyz, obs.quality, obs.angle_rad, obs.width_m)
        t3 = time.perf_counter()
        velocity = policy.command(grid, arm.camera_xyz)
        t4 = time.perf_counter()
        if velocity is None:
            break
        arm.follow(np.asarray(velocity) * arm.speed_mps, 0.0, arm.control_period_s)
        t5 = time.perf_counter()
        for name, dt in (("render_ms", t1 - t0), ("perception_ms", t2 - t1), ("map_ms", t3 - t2),
                         ("policy_ms", t4 - t3), ("physics_ik_ms", t5 - t4)):
            stages[name].append(dt * 1e3)
    return time.perf_counter() - start_wall, arm.sim_time_s - start_sim


def run(repeats: int) -> dict:
    world, settings, trained = _world(20)
    world.env.reset(seed=0)
    stages: dict[str, list] = defaultdict(list)
    ratios = []
    for _ in range(repeats):
        wall, sim = _timed_reach(world, stages)
        ratios.append(wall / sim)
    figures = {"mvp_reach_wall_per_sim_s (target <= 0.25)": float(np.median(ratios))}
    figures.update({f"step_{k}": float(np.median(v)) for k, v in stages.items()})

    start = time.perf_counter()
    records = []

    def add_attempt(record: dict) -> bool:
        records.append(record)
        return True

    pile = run_pile(world, settings, 0, add_attempt)
    figures["pile_20_objects_wall_s"] = time.perf_counter() - start
    figures["pile_20_objects_attempts"] = pile["attempts"]
    figures["pile_20_objects_picked"] = pile["picked"]
    figures["pile_weights"] = "shipped checkpoint" if trained else "random (no shipped checkpoint)"
    world.env.close()
    return figures
