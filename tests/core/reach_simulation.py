"""A reach simulated as the pick loop runs it, for the policies' tests: at each 10 Hz step,
observe if asked (a coarse synthetic detection of the footprint below the camera), then
position += v * 0.1 m/s * 0.1 s until ``command`` returns None."""

from __future__ import annotations

import math

import numpy as np

from mvp_tasks.mapping.grid_map import GridMap
from mvp_tasks.planning.mvp import footprint_width_m

STEP_M = 0.1 * 0.1  # speed x control period
START = np.array([0.0, 0.0, 0.5])


def _scene_quality(x, y):
    """A deterministic 'pile': two good grasp spots on a mediocre background."""
    return 0.3 + 0.6 * np.exp(-((x - 0.05) ** 2 + (y + 0.04) ** 2) / (2 * 0.01**2)) + 0.5 * np.exp(
        -((x + 0.06) ** 2 + (y - 0.05) ** 2) / (2 * 0.015**2)
    )


def _observe_from(grid: GridMap, camera_xyz, rng, pixels=40):
    """A coarse synthetic detection of the footprint below the camera."""
    half = 0.5 * footprint_width_m(camera_xyz[2], math.radians(58.0))
    u = np.linspace(-half, half, pixels)
    x, y = np.meshgrid(camera_xyz[0] + u, camera_xyz[1] + u, indexing="ij")
    x, y = x.ravel(), y.ravel()
    q = np.clip(_scene_quality(x, y) + rng.normal(0, 0.1, x.size), 0, 1)
    pts = np.stack([x, y, np.full(x.size, 0.03)], axis=1)
    grid.add_observation(pts, q, rng.uniform(0, np.pi, x.size), np.full(x.size, 0.04))


def _reach(policy, grid, start=START, max_steps=400, rng=None):
    """Run one reach; returns (positions, velocities, views)."""
    rng = np.random.default_rng(0) if rng is None else rng
    policy.reset(start)
    position = np.array(start, dtype=float)
    positions, velocities, views = [position.copy()], [], 0
    for _ in range(max_steps):
        if policy.wants_observation(position):
            views += 1
            _observe_from(grid, position, rng)
        v = policy.command(grid, position)
        if v is None:
            return np.array(positions), np.array(velocities).reshape(-1, 3), views
        velocities.append(v)
        position = position + v * STEP_M
        positions.append(position.copy())
    raise AssertionError(f"{type(policy).__name__} did not finish in {max_steps} steps")
