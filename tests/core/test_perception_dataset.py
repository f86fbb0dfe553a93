"""Grasp shards: format round trip, validation, scene split, exact augmentation, Dataset."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from mvp_tasks.perception.preprocessing import inpaint_depth, normalise_depth
from mvp_tasks.perception.train.dataset import (
    GraspShard,
    GraspShardDataset,
    dihedral_transform,
    list_shards,
    read_shard,
    split_shards,
    write_shard,
)
from mvp_tasks.perception.train.targets import draw_targets

META = {"seed": 7, "recipe": {"generator": "unit-test", "objects": 3}}


def _shard_arrays(rng: np.random.Generator, n: int = 3, size: int = 48):
    depth = rng.uniform(0.4, 0.5, (n, size, size)).astype(np.float32)
    depth[:, :3, :3] = np.nan
    grasps = np.array([[i, rng.uniform(10, size - 10), rng.uniform(10, size - 10),
                        rng.uniform(0, np.pi), rng.uniform(6, 20), rng.uniform(3, 8)]
                       for i in range(n) for _ in range(2)], np.float32)
    return depth, grasps


def test_shard_round_trip(tmp_path):
    depth, grasps = _shard_arrays(np.random.default_rng(0))
    path = write_shard(tmp_path / "scene_000.npz", depth, grasps, META)
    shard = read_shard(path)
    np.testing.assert_array_equal(shard.depth_m, depth)
    np.testing.assert_array_equal(shard.grasps, grasps)
    assert shard.metadata["recipe"] == META["recipe"] and shard.metadata["seed"] == 7
    assert shard.metadata["format"].startswith("mvp_tasks.grasp-shard/")
    assert shard.num_images == 3 and shard.image_size == 48
    np.testing.assert_array_equal(shard.grasps_of(1), grasps[grasps[:, 0] == 1, 1:])
    assert list_shards(tmp_path) == [path]


@pytest.mark.parametrize("change,match", [
    (lambda d, g, m: (d.astype(np.float64), g, m), "depth_m must be"),
    (lambda d, g, m: (d[:, :, :40], g, m), "depth_m must be"),
    (lambda d, g, m: (d, g[:, :5], m), "grasps must be"),
    (lambda d, g, m: (d, g + np.array([5, 0, 0, 0, 0, 0], np.float32), m), "image indices"),
    (lambda d, g, m: (d, g * np.array([1, 1, 1, 1, -1, 1], np.float32), m), "width_px"),
    (lambda d, g, m: (d, g, {"seed": 1}), "'recipe'"),
])
def test_shard_validation(change, match):
    depth, grasps = _shard_arrays(np.random.default_rng(1))
    with pytest.raises(ValueError, match=match):
        GraspShard(*change(depth, grasps, dict(META)))


def test_split_is_by_shard_seeded_and_disjoint(tmp_path):
    paths = [tmp_path / f"s{i}.npz" for i in range(10)]
    train, val = split_shards(paths, 0.2, seed=3)
    assert len(val) == 2 and len(train) == 8 and not set(train) & set(val)
    assert split_shards(paths, 0.2, seed=3) == (train, val)
    assert split_shards(paths[:2], 0.01, seed=0)[1]  # at least one held out
    with pytest.raises(ValueError, match="at least 2 shards"):
        split_shards(paths[:1], 0.2, seed=0)


@pytest.mark.parametrize("k", [0, 1, 2, 3])
@pytest.mark.parametrize("flip", [False, True])
def test_dihedral_transform_moves_image_and_grasps_together(k, flip):
    rng = np.random.default_rng(k + 10 * flip)
    size = 60
    depth = rng.normal(size=(size, size)).astype(np.float32)
    grasps = np.array([[20.0, 35.0, 0.4, 24.0, 8.0], [40.0, 18.0, 2.2, 30.0, 10.0]])
    t_depth, t_grasps = dihedral_transform(depth, grasps, k, flip)
    expected = depth[:, ::-1] if flip else depth
    np.testing.assert_array_equal(t_depth, np.rot90(expected, k))
    # targets drawn on moved grasps == targets moved with the image
    before = draw_targets(grasps, (size, size))
    after = draw_targets(t_grasps, (size, size))

    def move(img):
        return np.rot90(img[:, ::-1] if flip else img, k)

    np.testing.assert_array_equal(after.quality, move(before.quality))
    # the doubled angle turns by 2 * 90 k degrees and is mirrored by the flip
    sign = -1.0 if flip else 1.0
    rot = (-1.0) ** k
    np.testing.assert_allclose(after.cos2phi, rot * move(before.cos2phi), atol=1e-6)
    np.testing.assert_allclose(after.sin2phi, rot * sign * move(before.sin2phi), atol=1e-6)
    assert np.all((t_grasps[:, 2] >= 0) & (t_grasps[:, 2] < np.pi))


def test_dataset_items_match_inference_preprocessing_and_targets(tmp_path):
    rng = np.random.default_rng(2)
    for i in range(2):
        write_shard(tmp_path / f"s{i}.npz", *_shard_arrays(rng), {**META, "seed": i})
    data = GraspShardDataset(list_shards(tmp_path))
    assert len(data) == 6 and data.image_size == 48
    x, y = data[4]
    assert x.shape == (1, 48, 48) and y.shape == (4, 48, 48) and x.dtype == torch.float32
    assert torch.isfinite(x).all()
    np.testing.assert_array_equal(x[0].numpy(), normalise_depth(inpaint_depth(data.depth_m[4])))
    np.testing.assert_array_equal(y.numpy(), draw_targets(data.grasps(4), (48, 48)).stack())
    assert len(data.labels(4)) == 2


def test_dataset_augmentation_is_seeded_by_epoch(tmp_path):
    write_shard(tmp_path / "s.npz", *_shard_arrays(np.random.default_rng(3), n=8), META)
    a = GraspShardDataset([tmp_path / "s.npz"], augment=True, seed=5)
    b = GraspShardDataset([tmp_path / "s.npz"], augment=True, seed=5)
    same = all(torch.equal(a[i][1], b[i][1]) for i in range(8))
    a.set_epoch(1)
    changed = any(not torch.equal(a[i][0], b[i][0]) for i in range(8))
    assert same and changed


def test_gripper_jaw_is_drawn_at_the_depth_like_the_labels(tmp_path):
    depth, grasps = _shard_arrays(np.random.default_rng(3), n=2, size=48)
    depth[1, 20, 30] = 0.4
    camera = {"K": [[300.0, 0.0, 48.0], [0.0, 300.0, 48.0], [0.0, 0.0, 1.0]], "crop": {"size": 96}}
    recipe = {**META["recipe"], "labels": {"jaw_length_m": 0.02}}
    write_shard(tmp_path / "a.npz", depth, grasps, META)  # no camera recorded
    write_shard(tmp_path / "b.npz", depth, grasps, {**META, **camera, "recipe": recipe})
    data = GraspShardDataset(sorted(list_shards(tmp_path)))
    assert data.gripper_jaw_px(1, 20.0, 30.0) is None
    assert not data.knows_gripper_jaw(1) and data.knows_gripper_jaw(3)
    # image 3 is shard b's image 1; the 96 px crop was resized to 48 px: f = 150 shard px
    assert data.gripper_jaw_px(3, 20.2, 29.8) == pytest.approx(0.02 * 150.0 / 0.4)
    z = inpaint_depth(depth[0])[1, 1]  # a hole: the inpainted depth, as the network saw it
    assert data.gripper_jaw_px(2, 1.0, 1.0) == pytest.approx(0.02 * 150.0 / z, rel=1e-6)
