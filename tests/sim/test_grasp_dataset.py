"""scripts/make_grasp_dataset.py end to end on a tiny pile (CPU simulator)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
import make_grasp_dataset  # noqa: E402

from mvp_tasks.cli import tool_config  # noqa: E402
from mvp_tasks.perception.train.dataset import GraspShardDataset, list_shards, read_shard  # noqa: E402

ARGS = ["piles=1", "views_per_pile=2", "num_objects=3", "seed=0", "first_pile_seed=5", "progress=false"]


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    a, b = tmp_path_factory.mktemp("a"), tmp_path_factory.mktemp("b")
    meta = make_grasp_dataset.make_dataset(tool_config("make_grasp_dataset", [f"out={a}", *ARGS]))
    assert make_grasp_dataset.main([f"out={b}", *ARGS]) == 0
    return a, b, meta


def _arrays(folder: Path) -> dict:
    with np.load(folder / "shard_00000.npz") as data:
        return {k: data[k] for k in data.files}


def test_shard_has_the_documented_arrays(two_runs):
    a, _, meta = two_runs
    data = _arrays(a)
    assert {"depth_m", "grasps", "pile_seed", "camera_height_m", "metadata_json"} <= set(data)
    assert data["depth_m"].shape == (2, 300, 300) and data["depth_m"].dtype == np.float32
    assert data["grasps"].ndim == 2 and data["grasps"].shape[1] == 6 and data["grasps"].dtype == np.float32
    assert data["pile_seed"].tolist() == [5, 5] and data["pile_seed"].dtype == np.int64
    assert np.all((data["camera_height_m"] >= 0.2 - 0.005) & (data["camera_height_m"] <= 0.5 + 0.005))
    assert len(data["grasps"]) > 0, "a 3-object pile seen twice should give some grasps"
    g = data["grasps"]
    assert set(np.unique(g[:, 0])) <= {0.0, 1.0}
    assert np.all((g[:, 1:3] >= -0.5) & (g[:, 1:3] < 299.5))
    assert np.all((g[:, 3] >= 0) & (g[:, 3] < np.pi)) and np.all(g[:, 4:] > 0)
    # the labels sit on objects: the depth under each centre is finite and above the floor
    depth = data["depth_m"][g[:, 0].astype(int), np.round(g[:, 1]).astype(int), np.round(g[:, 2]).astype(int)]
    heights = data["camera_height_m"][g[:, 0].astype(int)]
    seen = np.isfinite(depth)
    assert seen.mean() > 0.8
    assert np.all(depth[seen] < heights[seen] - 0.003)
    # the perception colleague's reader and dataset accept it
    shard = read_shard(a / "shard_00000.npz")
    assert shard.metadata["seed"] == 0 and shard.metadata["pile_seeds"] == [5]
    x, y = GraspShardDataset(list_shards(a))[0]
    assert tuple(x.shape) == (1, 300, 300) and tuple(y.shape) == (4, 300, 300)
    on_disk = json.loads((a / "meta.json").read_text())
    assert on_disk["complete"] and on_disk["counts"]["images"] == 2 == meta["counts"]["images"]
    assert on_disk["counts"]["grasps"] == len(g)
    assert (a / "preview.png").stat().st_size > 0


def test_same_seed_same_shards(two_runs):
    a, b, _ = two_runs
    first, second = _arrays(a), _arrays(b)
    for key in ("depth_m", "grasps", "pile_seed", "camera_height_m", "metadata_json"):
        np.testing.assert_array_equal(first[key], second[key], err_msg=key)


def test_eval_breakdown_bands_accuracy_by_camera_height(two_runs):
    import eval_ggcnn

    a, _, _ = two_runs
    from mvp_tasks.perception.weights import default_weights_path, load_weights

    net, _ = load_weights(default_weights_path())
    paths = list_shards(a)
    data = GraspShardDataset(paths)
    report = eval_ggcnn.breakdown(net, data, paths, np.arange(len(data)), batch_size=2, band_m=0.05)
    bands = report["iou_accuracy_by_camera_height_m"]
    labelled = sum(report["outcomes"].values())
    assert sum(b["images"] for b in bands.values()) == labelled >= 1
    heights = _arrays(a)["camera_height_m"]
    for name in bands:  # each band holds the heights it names
        lo, hi = (float(v) for v in name.split("-"))
        assert any(lo <= h < hi for h in heights)
        assert 0.0 <= bands[name]["iou_accuracy"] <= 1.0
        assert 0.0 <= bands[name]["iou_accuracy_hand"] <= 1.0
    # the labels' own maps, drawn with the gripper's jaw and searched to the border, hit every image
    ceiling = eval_ggcnn.breakdown(None, data, paths, np.arange(len(data)), batch_size=2, band_m=0.05)
    assert ceiling["iou_accuracy_hand"] == 1.0
    assert all(b["iou_accuracy_hand"] == 1.0 for b in ceiling["iou_accuracy_by_camera_height_m"].values())
