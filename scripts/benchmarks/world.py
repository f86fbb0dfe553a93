"""World figures: pile reset, one depth frame, 0.1 s of physics with 20 objects."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.sensors.depth import D435Depth
from mvp_tasks.tasks import read_wrist_frame

from .timing import median_s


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
    env.close()
    return {
        "reset_20_object_pile_s (target <= 3)": reset_s,
        "depth_frame_640x480_render_readback_ms (target <= 25)": render_s * 1e3,
        "depth_frame_with_d435_model_ms": frame_s * 1e3,
        "d435_sensor_model_ms": sensor_s * 1e3,
        "physics_0.1s_20_objects_ms (target <= 15)": physics_s * 1e3,
    }
