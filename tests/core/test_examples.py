"""The README's worked example: a detector of one's own, plugged in through a config file."""

from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate

from mvp_tasks.experiment.observation import to_world
from mvp_tasks.interfaces import GraspPredictor
from mvp_tasks.sensors.camera import WristFrame, intrinsics_from_fov

REPO = Path(__file__).resolve().parents[2]


def test_the_readme_shows_the_example_detector_as_it_is():
    source = (REPO / "examples" / "nearest_surface.py").read_text()
    assert f"```python\n{source}```" in (REPO / "README.md").read_text()


def test_the_example_detector_composes_and_grasps_the_nearest_surface(monkeypatch):
    monkeypatch.syspath_prepend(str(REPO / "examples"))
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=[f"hydra.searchpath=[file://{REPO / 'examples' / 'conf'}]",
                                           "perception=nearest_surface"])
    detector = instantiate(cfg.perception)
    assert isinstance(detector, GraspPredictor)
    depth = np.full((300, 300), 0.55, np.float32)  # the floor, and a box 15 cm nearer the camera
    depth[100:140, 150:200] = 0.4
    depth[0, :5] = np.nan
    maps = detector.predict(depth, intrinsics_from_fov(300, 300, np.deg2rad(40.0)))
    assert maps.quality[120, 170] == 1.0 and maps.quality[10, 10] == 0.0 and (maps.quality[0, :5] == 0).all()
    pose = np.diag([1.0, -1.0, -1.0, 1.0])  # looking straight down from 0.55 m
    pose[2, 3] = 0.55
    frame = WristFrame(depth, intrinsics_from_fov(300, 300, np.deg2rad(40.0)), pose, 0.0)
    obs = to_world(frame, maps)
    box = obs.quality == 1.0
    np.testing.assert_allclose(obs.points_xyz[box, 2], 0.15, atol=1e-6)  # the box's top, 15 cm up
