"""The D435 model in the rendered world: a black box loses depth from farther and at a slant, a
transparent mug shows the floor behind it or nothing, a matte object and the ideal sensor are
unchanged."""

from __future__ import annotations

from dataclasses import dataclass, replace

import gymnasium as gym
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.arm.panda import PandaArm
from mvp_tasks.objects.procedural import make_object
from mvp_tasks.sensors.depth import D435Depth, IdealDepth
from mvp_tasks.tasks import read_wrist_frame
from mvp_tasks.tasks.wrist_camera import _sapien_camera

BOX, MUG = 1, 5  # household library indices: a box and a mug


@dataclass
class OneObject:
    """An object set of one household object, in the given material."""

    index: int
    material: str

    def sample(self, rng, num_adversarial, num_household):
        return [replace(make_object("household", self.index), material=self.material)]


def _sensor(ideal: bool = False):
    kind = IdealDepth if ideal else D435Depth
    return kind(width=300, height=300, fov_y_deg=38.2166)  # the default crop sensor's view


def _views(index: int, material: str, heights=(0.5, 0.25), tilt_deg: float = 0.0, lift_m: float = 0.0,
           ideal: bool = False):
    """(depth, the object's pixels) per camera height, straight above the object lying at the bin's centre."""
    env = gym.make("ClutterBin-v1", num_objects=1, num_adversarial=0, object_set=OneObject(index, material),
                   sensor=_sensor(ideal))
    try:
        env.reset(seed=1)
        base = env.unwrapped
        quat = Rotation.from_euler("x", tilt_deg, degrees=True).as_quat()[[3, 0, 1, 2]]
        # on the floor, or (``lift_m``) held above it; rendered where it is set (no physics step)
        xyz = [0.0, 0.0, float(base.object_models[0].extents_m[2] / 2 + lift_m)]
        arm = PandaArm(env=env, seed=1)
        views = []
        for z in heights:
            arm.move_to_start(np.array([0.0, 0.0, z]))
            base._set_pose(base.objects[0], xyz, quat)
            frame = read_wrist_frame(env)
            pixels = _sapien_camera(env).get_picture("PositionSegmentation")[..., 3] == int(base.objects[0].per_scene_id[0])
            views.append((frame, pixels))
        return views
    finally:
        env.close()


def _valid_share(view) -> float:
    frame, pixels = view
    return float(np.isfinite(frame.depth_m[pixels]).mean())


def test_a_black_box_keeps_more_depth_from_closer_and_head_on():
    far, near = _views(BOX, "black")  # its top about 0.47 m and 0.22 m from the camera
    assert _valid_share(near) > 0.9 and _valid_share(far) < 0.2
    # from the same range, about 0.3 m: head on, and turned 55 deg about the camera's x axis
    (head_on,), (slanted,) = (_views(BOX, "black", heights=(0.4,), tilt_deg=t, lift_m=0.05) for t in (0.0, 55.0))
    assert _valid_share(slanted) < _valid_share(head_on) - 0.2


def test_a_transparent_mug_shows_the_floor_behind_it_or_nothing():
    for frame, pixels in _views(MUG, "transparent"):
        depth = frame.depth_m[pixels]
        seen = depth[np.isfinite(depth)]
        assert 0.3 < np.isnan(depth).mean() < 0.7
        floor = frame.camera_xyz[2]  # looking straight down at the floor, z-depth = the height
        assert np.abs(np.median(seen) - floor) < 0.01 and np.all(np.abs(seen - floor) < 0.02)


def test_a_matte_object_and_the_ideal_sensor_are_unchanged():
    for index in (BOX, MUG):
        matte = _views(index, "matte")
        for material in ("black", "transparent"):
            for (lossy, pixels), (plain, _) in zip(_views(index, material), matte):
                np.testing.assert_array_equal(lossy.depth_m[~pixels], plain.depth_m[~pixels])
        for material in ("black", "transparent"):
            ideal_lossy, ideal_plain = _views(index, material, ideal=True), _views(index, "matte", ideal=True)
            for (a, _), (b, _) in zip(ideal_lossy, ideal_plain):
                np.testing.assert_array_equal(a.depth_m, b.depth_m)


@pytest.mark.parametrize("share", [0.0])
def test_a_world_without_challenging_objects_has_no_material_codes(share):
    from mvp_tasks.objects.procedural import ProceduralObjectSet

    env = gym.make("ClutterBin-v1", num_objects=6, sensor=_sensor(),
                   object_set=ProceduralObjectSet(black_share=share, transparent_share=share))
    try:
        env.reset(seed=0)
        assert not env.unwrapped.material_codes.any()
    finally:
        env.close()
