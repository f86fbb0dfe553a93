"""Rendering a pile's labelled training views: the wrist camera put at random viewpoints by the
arm's IK, its depth through the sensor model, GG-CNN's centre crop, and the pile's grasps
projected into it (what ``scripts/make_grasp_dataset.py`` writes into shards).

The simulator is imported inside the functions that need it: importing this module does not
start it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from mvp_tasks.arm.kinematics import rotation_z
from mvp_tasks.datatypes import ExecutionRule
from mvp_tasks.perception.preprocessing import centre_crop
from mvp_tasks.perception.train.labels import LabelConfig, label_pile
from mvp_tasks.perception.train.projection import project_grasps, visible
from mvp_tasks.perception.train.solids import BinSpec

#: camera_link rotation (columns: its x = view direction, y, z in the world) looking straight down.
CAMERA_DOWN = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
#: Objects beyond this world x are parked off-stage (removed from the pile).
PARKED_X_M = 2.5


@dataclass(frozen=True)
class ViewSampling:
    """How a pile's views are drawn: ``views_per_pile`` camera positions, height in
    [``min_height_m``, ``max_height_m``] by ``height_density`` (:data:`HEIGHT_DENSITIES`), optical
    centre over the bin's inner square grown by ``xy_margin_m``, yaw uniform in +-``max_yaw_deg``,
    looking straight down; ``seed`` seeds the viewpoints and the label sampling; a grasp is kept
    when the depth at its centre is within ``occlusion_tolerance_m`` of the object's top;
    ``crop_size``: the centre crop kept."""

    views_per_pile: int
    seed: int
    min_height_m: float
    max_height_m: float
    xy_margin_m: float
    max_yaw_deg: float
    occlusion_tolerance_m: float
    crop_size: int
    height_density: str = "uniform"

    def __post_init__(self) -> None:
        if self.height_density not in HEIGHT_DENSITIES:
            raise ValueError(f"ViewSampling.height_density={self.height_density!r}: expected one of {HEIGHT_DENSITIES}")
        if not 0 < self.min_height_m <= self.max_height_m:
            raise ValueError(f"ViewSampling: need 0 < min_height_m <= max_height_m, got {self.min_height_m}, "
                             f"{self.max_height_m}")


#: How a view's height is drawn. ``uniform``: uniform in height. ``inverse_square``: density
#: proportional to 1 / h^2, the pixels a view from height h puts into one cell of the grid map
#: (about 117 of a 5 mm cell at 0.2 m, 19 at 0.5 m): the heights the map's observations come
#: from when the views themselves are spread evenly in height, as the controllers' are.
HEIGHT_DENSITIES = ("uniform", "inverse_square")


def sample_height(rng: np.random.Generator, views: ViewSampling) -> float:
    """A camera height by ``views.height_density``; one draw from ``rng`` either way."""
    low, high = views.min_height_m, views.max_height_m
    if views.height_density == "uniform":
        return float(rng.uniform(low, high))
    return float(1.0 / (1.0 / low - rng.uniform() * (1.0 / low - 1.0 / high)))  # inverse_square: 1 / h uniform


class CameraMover:
    """Puts the wrist camera at a pose by the arm's IK (kinematics only, no physics step).

    Make one after each ``env.reset``: the task rebuilds its scene, robot included, per pile.
    """

    def __init__(self, env) -> None:
        import sapien

        from mvp_tasks.tasks import HOME_QPOS

        self._sapien = sapien
        self.robot = env.unwrapped.agent.robot
        self.art = self.robot._objs[0]
        self.model = self.art.create_pinocchio_model()
        links = [link.name for link in self.art.get_links()]
        self.link_index = next(i for i, name in enumerate(links) if name.endswith("camera_link"))
        self.home = np.concatenate([HOME_QPOS, self.art.get_qpos()[7:]]).astype(np.float64)

    def move(self, xyz: np.ndarray, yaw_rad: float) -> bool:
        """IK for camera_link at ``xyz`` (world) looking down, rotated ``yaw_rad`` about z."""
        import torch

        T = np.eye(4)
        T[:3, :3] = rotation_z(yaw_rad) @ CAMERA_DOWN
        T[:3, 3] = xyz
        target = self.art.get_root_pose().inv() * self._sapien.Pose(T.astype(np.float32))
        q, ok, _ = self.model.compute_inverse_kinematics(self.link_index, target, initial_qpos=self.home,
                                                         active_qmask=[1] * 7 + [0, 0])
        if not ok:
            return False
        q = np.asarray(q, dtype=np.float64)
        q[7:] = self.home[7:]
        self.robot.set_qpos(torch.as_tensor(q, dtype=torch.float32)[None])
        return True


def sample_viewpoint(rng: np.random.Generator, views: ViewSampling, bin_inner_m: float
                     ) -> tuple[np.ndarray, float]:
    """A camera position over the bin and a yaw, as :class:`ViewSampling` draws them."""
    half = bin_inner_m / 2 + views.xy_margin_m
    xy = rng.uniform(-half, half, size=2)
    z = sample_height(rng, views)
    yaw = np.deg2rad(rng.uniform(-views.max_yaw_deg, views.max_yaw_deg))
    return np.array([xy[0], xy[1], z]), float(yaw)


def pile_geometry(env) -> tuple[list, np.ndarray]:
    """Convex parts and poses of the objects still in play (parked ones are left out)."""
    base = env.unwrapped
    poses = base.object_poses().astype(np.float64)
    keep = poses[:, 0] < PARKED_X_M
    parts = [m.collision_parts for m, k in zip(base.object_models, keep) if k]
    return parts, poses[keep]


def render_pile(env, pile_seed: int, views: ViewSampling, config: LabelConfig, bin_spec: BinSpec,
                timing: dict, rule: ExecutionRule | None = None) -> dict:
    """Reset to a pile, label it (the grasps the hand can execute by ``rule``, default
    ``ExecutionRule()``), render its views: depth crops, grasp rows and statistics."""
    from mvp_tasks.tasks import read_wrist_frame

    t0 = time.perf_counter()
    env.reset(seed=int(pile_seed))
    mover = CameraMover(env)
    t1 = time.perf_counter()
    parts, poses = pile_geometry(env)
    world = label_pile(parts, poses, np.random.default_rng([views.seed, pile_seed, 1]), config, bin_spec, rule=rule)
    t2 = time.perf_counter()
    rng = np.random.default_rng([views.seed, pile_seed, 0])
    depths, rows, heights, ik_failures = [], [], [], 0
    while len(depths) < views.views_per_pile:
        xyz, yaw = sample_viewpoint(rng, views, bin_spec.inner_m)
        if ik_failures > 10 * views.views_per_pile:
            raise RuntimeError(f"pile {pile_seed}: the camera did not reach {ik_failures} viewpoints")
        if not mover.move(xyz, yaw):
            ik_failures += 1
            continue
        frame = read_wrist_frame(env)
        if (np.linalg.norm(frame.cam_to_world[:3, 3] - xyz) > 0.005
                or frame.cam_to_world[2, 2] > -0.999):  # the optical axis must point down
            ik_failures += 1
            continue
        crop = centre_crop(frame.depth_m.shape, views.crop_size, views.crop_size)
        projected = project_grasps(world, frame.K, frame.cam_to_world, crop.row0, crop.col0, views.crop_size)
        image = projected.take(visible(projected, frame.depth_m, views.occlusion_tolerance_m))
        size = views.crop_size
        depths.append(frame.depth_m[crop.row0:crop.row0 + size, crop.col0:crop.col0 + size].copy())
        rows.append(image.rows)
        heights.append(frame.cam_to_world[2, 3])
    t3 = time.perf_counter()
    timing["reset_s"] += t1 - t0
    timing["labels_s"] += t2 - t1
    timing["render_s"] += t3 - t2
    return {"depth_m": np.stack(depths).astype(np.float32), "rows": rows,
            "camera_height_m": np.array(heights, np.float32), "world_grasps": len(world),
            "objects": len(parts), "objects_with_grasps": len(np.unique(world.object_index)),
            "ik_failures": ik_failures}
