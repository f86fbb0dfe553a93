"""The loop's observation path: angles about world z from image-plane finger axes."""

import numpy as np

from mvp_tasks.experiment.observation import finger_axis_world
from mvp_tasks.perception.preprocessing import wrap_angle_half_turn


def test_the_one_angle_wrapper_is_np_mod_in_0_pi_over_arctan2s_range():
    """``wrap_angle_half_turn`` equals ``np.mod(a, pi)`` bit for bit, except where float32
    rounding lands ``np.mod`` on pi itself: there it gives 0, the same axis, inside [0, pi)."""
    pi = np.float32(np.pi)
    rng = np.random.default_rng(0)
    edges = [0.0, -0.0, pi, -pi, np.nextafter(pi, 0), np.nextafter(-pi, 0), -1e-8, -1e-30, 1e-30,
             np.nan, np.float32(np.pi / 2), -np.float32(np.pi / 2)]
    y, x = rng.standard_normal((2, 200_000)).astype(np.float32)
    angles = np.concatenate([np.array(edges, np.float32), np.arctan2(y, x),
                             rng.uniform(-pi, pi, 100_000).astype(np.float32)])
    got, expected = wrap_angle_half_turn(angles), np.mod(angles, pi)
    assert got.dtype == np.float32
    valid = ~np.isnan(angles)
    assert np.all((got[valid] >= 0) & (got[valid] < pi))
    on_pi = expected == pi
    assert on_pi[:len(edges)].sum() == 2  # -1e-8 and -1e-30 round onto pi
    np.testing.assert_array_equal(got[on_pi], 0.0)
    np.testing.assert_array_equal(got.view(np.uint32)[valid & ~on_pi], expected.view(np.uint32)[valid & ~on_pi])
    assert np.isnan(got[~valid]).all()


def test_finger_axis_world_measures_the_axis_about_world_z():
    # camera looking straight down, turned 30 degrees about world z
    yaw = np.deg2rad(30.0)
    down = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])  # OpenCV camera -> world
    turn = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
    pose = np.eye(4)
    pose[:3, :3] = turn @ down
    image_angles = np.linspace(0.0, np.pi, 50, endpoint=False, dtype=np.float32)
    axes = pose[:3, :3] @ np.stack([np.cos(image_angles), -np.sin(image_angles),
                                    np.zeros_like(image_angles)])
    expected = np.mod(np.arctan2(axes[1], axes[0]), np.pi)
    got = finger_axis_world(image_angles, pose)
    difference = np.abs(np.mod(got - expected + np.pi / 2, np.pi) - np.pi / 2)
    assert difference.max() < 1e-6 and got.min() >= 0.0 and got.max() < np.pi
