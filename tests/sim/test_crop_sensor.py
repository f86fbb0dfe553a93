"""The default sensor renders only the 300 x 300 pixels the detector sees: the same depth as the
centre of the full 640 x 480 D435 image, pixel for pixel."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
from hydra.utils import instantiate
from omegaconf import OmegaConf

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.arm.panda import PandaArm
from mvp_tasks.perception.preprocessing import centre_crop
from mvp_tasks.sensors.depth import IdealDepth
from mvp_tasks.tasks import read_wrist_frame

CONF = Path(__file__).resolve().parents[2] / "conf" / "sensor"


def _sensor(name: str, ideal: bool):
    cfg = OmegaConf.load(CONF / f"{name}.yaml")
    if "defaults" in cfg:  # d435_crop: d435 with its own size
        cfg = OmegaConf.merge(OmegaConf.load(CONF / "d435.yaml"), {k: v for k, v in cfg.items() if k != "defaults"})
    if ideal:
        return IdealDepth(width=cfg.width, height=cfg.height, fov_y_deg=cfg.fov_y_deg)
    return instantiate(cfg)


def _frames(sensor, seed: int = 4, moves=((0.0, 0.0, 0.0), (0.04, -0.03, -0.1))):
    env = gym.make("ClutterBin-v1", num_objects=12, sensor=sensor)
    try:
        env.reset(seed=seed)
        arm = PandaArm(env=env, seed=seed)
        arm.move_to_start()
        frames = []
        for move in moves:
            for _ in range(10):
                arm.follow(np.asarray(move), 0.0)
            frames.append(read_wrist_frame(env))
        return frames
    finally:
        env.close()


def test_the_crop_sensor_sees_the_centre_of_the_full_image():
    for ideal in (True, False):
        full, crop = _frames(_sensor("d435", ideal)), _frames(_sensor("d435_crop", ideal))
        for f, c in zip(full, crop):
            window = centre_crop(f.depth_m.shape, 300, 300)
            centre = f.depth_m[window.row0:window.row0 + 300, window.col0:window.col0 + 300]
            assert c.depth_m.shape == (300, 300)
            np.testing.assert_allclose(c.K[:2, :2], f.K[:2, :2], rtol=1e-6)  # the same focal length
            np.testing.assert_allclose(c.cam_to_world, f.cam_to_world, atol=1e-6)  # the same pose
            both = np.isfinite(centre) & np.isfinite(c.depth_m)
            diff = np.abs(centre[both] - c.depth_m[both])
            if ideal:  # the same rays: the same depth, to the renderer's 1 mm, but on a few silhouette pixels
                assert np.array_equal(np.isfinite(centre), np.isfinite(c.depth_m))
                off = np.zeros(centre.shape, bool)
                off[both] = diff > 1e-3 + 1e-6
                assert off.mean() <= 1e-3
                # every such pixel sits on a depth edge (a jump over 1 cm to a neighbour), where the D435
                # model drops pixels anyway
                jump = np.zeros(centre.shape)
                for axis in (0, 1):
                    step = np.abs(np.diff(centre, axis=axis))
                    pad = [(0, 0), (0, 0)]
                    pad[axis] = (1, 0)
                    jump = np.fmax(jump, np.pad(step, pad))
                    pad[axis] = (0, 1)
                    jump = np.fmax(jump, np.pad(step, pad))
                assert np.all(jump[off] > 0.01)
            else:  # the noise streams differ (other image sizes): equal within the noise model
                sigma = _sensor("d435", False).depth_sigma_m(np.nanmedian(centre))
                assert np.median(diff) <= 2 * sigma
                assert abs(np.isfinite(centre).mean() - np.isfinite(c.depth_m).mean()) < 0.02
