"""The wrist camera's depth-only shader pack (task.wrist_shader=depth, the default) renders the
same depth as SAPIEN's "minimal" pack, to the bit, in less time: the frames the detector gets do
not change."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from hydra.utils import instantiate
from omegaconf import OmegaConf

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.arm.panda import PandaArm
from mvp_tasks.sensors.depth import IdealDepth
from mvp_tasks.tasks import read_wrist_frame

CONF = Path(__file__).resolve().parents[2] / "conf" / "sensor"


def _d435_crop():
    cfg = OmegaConf.merge(OmegaConf.load(CONF / "d435.yaml"),
                          {k: v for k, v in OmegaConf.load(CONF / "d435_crop.yaml").items() if k != "defaults"})
    return instantiate(cfg)


def _frames(shader: str, sensor, seed: int) -> np.ndarray:
    env = gym.make("ClutterBin-v1", num_objects=12, sensor=sensor, wrist_shader=shader)
    try:
        env.reset(seed=seed)
        arm = PandaArm(env=env, seed=seed)
        arm.move_to_start()
        frames = []
        for _ in range(12):  # down and across the pile, turning about the vertical
            arm.follow([0.03, -0.02, -0.08], 0.3)
            frames.append(read_wrist_frame(env).depth_m)
        return np.stack(frames)
    finally:
        env.close()


@pytest.mark.parametrize("noisy", [False, True], ids=["ideal", "d435"])
def test_depth_shader_renders_the_minimal_packs_depth_exactly(noisy):
    sensor = (lambda: _d435_crop()) if noisy else (lambda: IdealDepth(width=300, height=300, fov_y_deg=38.2166))
    minimal, depth = _frames("minimal", sensor(), seed=5), _frames("depth", sensor(), seed=5)
    assert np.isfinite(minimal).mean() > 0.9  # the pile and the bin fill the frames
    np.testing.assert_array_equal(np.isnan(minimal), np.isnan(depth))
    np.testing.assert_array_equal(minimal[np.isfinite(minimal)], depth[np.isfinite(depth)])


def test_wrist_shader_names_its_choices():
    with pytest.raises(ValueError, match=r"task.wrist_shader must be one of \['minimal', 'depth'\], got 'rgb'"):
        gym.make("ClutterBin-v1", num_objects=0, wrist_shader="rgb")
