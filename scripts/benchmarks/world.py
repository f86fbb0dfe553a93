"""World figures: pile reset, one depth frame, the D435's material losses, 0.1 s of physics with 20 objects,
and the ground truth's grasps of a settled pile (what the judge and the oracle recompute when the pile moves)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.perception.train.labels import label_pile
from mvp_tasks.perception.train.solids import BinSpec
from mvp_tasks.sensors.depth import D435Depth
from mvp_tasks.sensors.materials import BLACK
from mvp_tasks.tasks import read_wrist_frame
from mvp_tasks.tasks.wrist_camera import _optical_pose, _sapien_camera, pixel_surfaces

from .timing import median_extra_s, median_s


def run(repeats: int) -> dict:
    env = gym.make("ClutterBin-v1", sensor=D435Depth())
    base = env.unwrapped
    seeds = iter(range(10_000))
    env.reset(seed=next(seeds))  # warm the object and mesh caches
    reset_s = median_s(lambda: env.reset(seed=next(seeds)), repeats, warmup=0)
    camera = base.scene.sensors["wrist_camera"]

    def render_and_read():
        base.scene.update_render(update_sensors=True, update_human_render_cameras=False)
        camera.capture()
        return camera.camera.get_picture("PositionSegmentation")[0][0].cpu().numpy()

    frame_repeats = max(repeats, 10)
    render_s = median_s(render_and_read, frame_repeats, warmup=3)
    frame_s = median_s(lambda: read_wrist_frame(env), frame_repeats, warmup=1)
    depth = read_wrist_frame(env).depth_m
    sensor_s = median_s(lambda: base.sensor.apply(np.nan_to_num(depth, nan=0.5)), frame_repeats)
    # physics on a freshly settled pile, with the robot's PD drives active (no rendering)
    env.reset(seed=next(seeds))
    physics_s = median_s(lambda: base.step_physics(10), max(repeats, 10), warmup=1)
    parts, poses = [m.collision_parts for m in base.object_models], base.object_poses().astype(np.float64)
    bin_spec = BinSpec(inner_m=base.BIN_INNER_M, wall_height_m=base.BIN_WALL_HEIGHT_M)
    labels_s = median_s(lambda: label_pile(parts, poses, np.random.default_rng(0), bin_spec=bin_spec), repeats,
                        warmup=1)
    env.close()
    return {
        **_material_losses(frame_repeats),
        "reset_20_object_pile_s (target <= 3)": reset_s,
        "depth_frame_640x480_render_readback_ms (target <= 25)": render_s * 1e3,
        "depth_frame_with_d435_model_ms": frame_s * 1e3,
        "d435_sensor_model_ms": sensor_s * 1e3,
        "physics_0.1s_20_objects_ms (target <= 15)": physics_s * 1e3,
        "ground_truth_grasps_20_object_pile_ms": labels_s * 1e3,
    }


def _material_losses(repeats: int) -> dict:
    """The cost of the black / transparent / specular losses on the default 300 x 300 crop, from the
    start of the reach: on a pile of the default world (seed 0: its own challenging objects), and
    with every object of that pile black (the worst case)."""
    env = gym.make("ClutterBin-v1", sensor=D435Depth(width=300, height=300, fov_y_deg=38.2166))
    base = env.unwrapped
    env.reset(seed=0)
    read_wrist_frame(env)
    camera = _sapien_camera(env)
    picture = camera.get_picture("PositionSegmentation")
    depth = np.where(picture[..., 2] < 0, -picture[..., 2] / 1000.0, np.nan).astype(np.float32)
    K, pose = camera.get_intrinsic_matrix().astype(np.float64), _optical_pose(camera)
    all_black = np.where(base.material_codes > 0, BLACK, 0).astype(np.uint8)
    all_black[[int(a.per_scene_id[0]) for a in base.objects]] = BLACK
    figures = {}
    for name, codes in (("pile_seed_0", base.material_codes), ("every_object_black", all_black)):
        surfaces = pixel_surfaces(picture, codes, K, pose)
        share = float(np.mean(surfaces.material > 0))
        extra_s = median_extra_s(lambda: base.sensor.apply(depth), lambda s=surfaces: base.sensor.apply(depth, s),
                                 4 * repeats, warmup=2)
        figures[f"material_losses_300x300_{name}_ms (target <= 2; {100 * share:.0f} % of pixels)"] = extra_s * 1e3
    env.close()
    return figures
