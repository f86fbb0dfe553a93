"""The shipped GG-CNN checkpoints: load with no download, carry their cards, find an obvious grasp."""

import json

import numpy as np
import pytest

from mvp_tasks.perception.ggcnn import GGCNNPredictor
from mvp_tasks.perception.weights import DEFAULT_NETWORK, default_weights_path
from mvp_tasks.sensors.camera import intrinsics_from_fov

NETWORKS = ("resunet", "ggcnn2", "ggcnn")


@pytest.mark.parametrize("network", NETWORKS)
def test_card_gives_the_data_recipe_seed_and_metrics(network):
    card = json.loads(default_weights_path(network).with_suffix(".json").read_text())
    assert card["network"] == network
    recipe = card["data"]["recipes"][0]
    assert recipe["task"] == "ClutterBin-v1" and recipe["piles"] > 0 and recipe["sensor"] == "d435"
    assert card["training"]["seed"] == 0
    assert 0.0 < card["metrics"]["val_iou_accuracy"] <= 1.0
    assert card["data"]["held_out"].startswith("whole shards")


def test_the_default_predictor_loads_the_shipped_resunet():
    assert DEFAULT_NETWORK == "resunet"
    predictor = GGCNNPredictor(num_threads=1)
    assert predictor.card.network == "resunet"
    assert predictor.weights_path == str(default_weights_path("resunet"))


@pytest.fixture(scope="module", params=NETWORKS)
def predictor(request):
    return GGCNNPredictor(network=request.param, num_threads=1)


def test_quality_peaks_on_a_box_across_its_narrow_side(predictor):
    K = intrinsics_from_fov(640, 480, np.deg2rad(58.0))
    depth = np.full((480, 640), 0.40, np.float32)
    depth[220:260, 290:350] = 0.36  # a box 4 cm tall, 40 px (rows) x 60 px (cols) seen from above
    maps = predictor.predict(depth, K)
    i, j = np.unravel_index(np.argmax(maps.quality), maps.quality.shape)
    row, col = maps.crop.to_image(i, j)
    assert 220 <= row < 260 and 290 <= col < 350
    # the fingers close across the 40 px side: the finger axis is vertical in the image (90 deg)
    assert abs(np.rad2deg(maps.angle_rad[i, j]) - 90.0) < 35.0
    assert 15.0 < maps.width_px[i, j] < 80.0


def test_all_nan_depth_gives_zero_quality(predictor):
    K = intrinsics_from_fov(640, 480, np.deg2rad(58.0))
    maps = predictor.predict(np.full((480, 640), np.nan, np.float32), K)
    assert maps.quality.max() == 0.0
