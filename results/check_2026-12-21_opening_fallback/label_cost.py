"""The labeller's cost under each opening fallback: label_pile on one settled 20-object pile (seed 1),
the rules side by side, medians of 3 (ms), and the grasps each finds.

    python label_cost.py
"""
import dataclasses
import time

import gymnasium as gym
import numpy as np

import mvp_tasks.tasks  # noqa: F401
from mvp_tasks.datatypes import ExecutionRule
from mvp_tasks.perception.train.labels import label_pile
from mvp_tasks.perception.train.solids import BinSpec
from mvp_tasks.sensors.depth import IdealDepth
env = gym.make("ClutterBin-v1", num_objects=20, sensor=IdealDepth()); base = env.unwrapped
env.reset(seed=1)
parts, poses = [m.collision_parts for m in base.object_models], base.object_poses().astype(np.float64)
spec = BinSpec(inner_m=base.BIN_INNER_M, wall_height_m=base.BIN_WALL_HEIGHT_M)
res = {k: [] for k in ("full", "steps")}
for _ in range(3):
    for k in ("full", "steps"):
        rule = dataclasses.replace(ExecutionRule(), opening_fallback=k)
        t = time.perf_counter(); g = label_pile(parts, poses, np.random.default_rng(0), bin_spec=spec, rule=rule)
        res[k].append(time.perf_counter() - t); n = len(g)
        res[k + "_n"] = n
print({k: (np.median(v) * 1e3 if isinstance(v, list) else v) for k, v in res.items()})
