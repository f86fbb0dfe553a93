"""ClutterBin-v1 on the CPU simulator: piles, camera geometry, depth, object folders."""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
from mvp_tasks.objects.mesh_dir import BadMeshError, MeshDirObjectSet
from mvp_tasks.objects.model import ObjectModel
from mvp_tasks.sensors.camera import fov_from_intrinsics
from mvp_tasks.sensors.depth import IdealDepth
from mvp_tasks.tasks import HOME_QPOS, read_wrist_frame


@pytest.fixture(scope="module")
def pile_env():
    env = gym.make("ClutterBin-v1")
    yield env
    env.close()


def test_same_seed_same_object_poses(pile_env):
    pile_env.reset(seed=11)
    first = pile_env.unwrapped.object_poses()
    names = [m.name for m in pile_env.unwrapped.object_models]
    pile_env.reset(seed=12)
    other = pile_env.unwrapped.object_poses()
    pile_env.reset(seed=11)
    again = pile_env.unwrapped.object_poses()
    assert [m.name for m in pile_env.unwrapped.object_models] == names
    np.testing.assert_array_equal(first, again)
    assert not np.allclose(first[:, :3], other[:, :3])


@pytest.mark.parametrize("seed", range(5))
def test_default_pile_stays_in_the_bin(pile_env, seed):
    pile_env.reset(seed=seed)
    base = pile_env.unwrapped
    assert len(base.objects) == 20
    assert sum(m.category == "adversarial" for m in base.object_models) == 10
    assert base.count_objects_in_bin() >= 19, base.pile_report
    assert base.count_objects_in_drop_bin() == 0
    flags = base.evaluate()  # ManiSkill's success / fail, as PickClutterYCB reports them
    assert not bool(flags["success"][0]) and bool(flags["fail"][0]) == (int(flags["objects_escaped"][0]) > 0)
    assert int(flags["objects_in_bin"][0]) + int(flags["objects_escaped"][0]) == 20


@pytest.fixture(scope="module")
def empty_env():
    env = gym.make("ClutterBin-v1", num_objects=0, sensor=IdealDepth())
    env.reset(seed=0)
    yield env
    env.close()


def test_home_pose_puts_the_camera_over_the_bin_looking_down(empty_env):
    np.testing.assert_allclose(empty_env.unwrapped.agent.robot.get_qpos()[0, :7].numpy(), HOME_QPOS, atol=0.02)
    frame = read_wrist_frame(empty_env)
    np.testing.assert_allclose(frame.camera_xyz, [0.0, 0.0, 0.5], atol=0.005)
    np.testing.assert_allclose(frame.cam_to_world[:3, 2], [0.0, 0.0, -1.0], atol=0.01)


def test_ideal_depth_of_an_empty_bin_from_half_a_metre(empty_env):
    frame = read_wrist_frame(empty_env)
    h, w = frame.depth_m.shape
    centre = frame.depth_m[h // 2 - 2:h // 2 + 2, w // 2 - 2:w // 2 + 2]
    height = frame.camera_xyz[2]
    assert abs(height - 0.5) < 0.005
    np.testing.assert_allclose(centre, height, atol=0.002)
    assert frame.depth_m.dtype == np.float32


def test_intrinsics_match_the_field_of_view(empty_env):
    frame = read_wrist_frame(empty_env)
    h, w = frame.depth_m.shape
    assert (w, h) == (640, 480)
    _, fov_y = fov_from_intrinsics(frame.K, w, h)
    assert abs(np.rad2deg(fov_y) - 58.0) < 0.05
    np.testing.assert_allclose(frame.K[:2, 2], [w / 2, h / 2], atol=0.5)


def test_configured_camera_size_and_fov():
    env = gym.make("ClutterBin-v1", num_objects=0, sensor=IdealDepth(width=320, height=240, fov_y_deg=45.0))
    env.reset(seed=0)
    frame = read_wrist_frame(env)
    env.close()
    assert frame.depth_m.shape == (240, 320)
    assert abs(np.rad2deg(fov_from_intrinsics(frame.K, 320, 240)[1]) - 45.0) < 0.05


@dataclass
class OneBox:
    """An object set of one box of known size."""

    extents: tuple = (0.06, 0.05, 0.04)

    def sample(self, rng, num_adversarial, num_household):
        box = trimesh.creation.box(extents=self.extents)
        return [ObjectModel("test_box", "household", box, (box,))]


def test_deprojected_box_top_lands_on_the_box():
    env = gym.make("ClutterBin-v1", num_objects=1, num_adversarial=0, object_set=OneBox(), sensor=IdealDepth())
    env.reset(seed=3)
    frame = read_wrist_frame(env)
    pose = env.unwrapped.object_poses()[0]
    env.close()
    rot = Rotation.from_quat(pose[[4, 5, 6, 3]])
    points = frame.points_world().reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)]
    local = rot.inv().apply(points - pose[:3])          # points in the box frame
    half = np.array(OneBox.extents) / 2
    up = rot.inv().apply([0.0, 0.0, 1.0])
    top_axis = int(np.argmax(np.abs(up)))               # the box axis pointing up
    others = [a for a in range(3) if a != top_axis]
    top = np.all(np.abs(local[:, others]) < half[others] - 0.004, axis=1) & (np.abs(local[:, top_axis]) > half[top_axis] - 0.01)
    assert top.sum() > 200, "the camera should see the box's top face"
    error = np.abs(np.abs(local[top, top_axis]) - half[top_axis])
    assert np.max(error) < 0.003
    assert np.median(error) < 0.001


def _write_meshes(folder, kinds):
    folder.mkdir()
    for i, kind in enumerate(kinds):
        if kind == "box":
            trimesh.creation.box(extents=(0.05, 0.04, 0.03)).export(folder / f"box{i}.obj")
        elif kind == "cylinder":
            trimesh.creation.cylinder(radius=0.02, height=0.06).export(folder / f"cyl{i}.stl")
        elif kind == "sphere":
            trimesh.creation.icosphere(radius=0.025).export(folder / f"sphere{i}.ply")
        elif kind == "empty":
            (folder / f"empty{i}.obj").write_text("# no geometry\n")
    return folder


def test_mesh_dir_objects_load_and_settle(tmp_path):
    objects = MeshDirObjectSet(adversarial_dir=str(_write_meshes(tmp_path / "adv", ["box", "cylinder"])),
                               household_dir=str(_write_meshes(tmp_path / "hh", ["sphere", "box"])),
                               scale=1.2, cache_dir=str(tmp_path / "cache"))
    env = gym.make("ClutterBin-v1", num_objects=4, object_set=objects, sensor=IdealDepth())
    env.reset(seed=0)
    base = env.unwrapped
    extents = sorted(np.round(np.max(m.extents_m), 3) for m in base.object_models)
    in_bin = base.count_objects_in_bin()
    env.close()
    assert in_bin == 4
    assert extents[-1] == pytest.approx(0.072, abs=1e-3)  # the 6 cm cylinder, scaled by 1.2


def test_mesh_dir_bad_mesh_is_named_or_skipped(tmp_path):
    adv = _write_meshes(tmp_path / "adv", ["box", "empty"])
    hh = _write_meshes(tmp_path / "hh", ["sphere"])
    objects = MeshDirObjectSet(adversarial_dir=str(adv), household_dir=str(hh), cache_dir=str(tmp_path / "c"))
    with pytest.raises(BadMeshError, match="empty1.obj"):
        objects.sample(np.random.default_rng(0), 2, 1)
    skipping = MeshDirObjectSet(adversarial_dir=str(adv), household_dir=str(hh), on_bad_mesh="skip",
                                cache_dir=str(tmp_path / "c"))
    with pytest.warns(UserWarning, match="empty1.obj"):
        picks = skipping.sample(np.random.default_rng(0), 2, 1)
    assert [p.name for p in picks].count("box0") == 2


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"num_objects": -1}, "task.num_objects"),
    ({"num_objects": 4, "num_adversarial": 5}, "task.num_adversarial"),
    ({"wave_size": 0}, "task.wave_size"),
])
def test_bad_task_parameters_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("ClutterBin-v1", **kwargs)


def test_bad_object_folders_are_named(tmp_path):
    with pytest.raises(ValueError, match="objects.adversarial_dir"):
        MeshDirObjectSet(adversarial_dir=str(tmp_path / "missing"), household_dir=str(tmp_path))
    (tmp_path / "empty_dir").mkdir()
    with pytest.raises(ValueError, match="holds no"):
        MeshDirObjectSet(adversarial_dir=str(tmp_path / "empty_dir"), household_dir=str(tmp_path / "empty_dir"))
    with pytest.raises(ValueError, match="objects.on_bad_mesh"):
        MeshDirObjectSet(adversarial_dir=str(tmp_path), household_dir=str(tmp_path), on_bad_mesh="ignore")
