"""The shipped GG-CNN checkpoints: load with no download, carry their cards, find an obvious grasp."""

import json
from dataclasses import replace

import numpy as np
import pytest

from mvp_tasks.datatypes import ExecutionRule
from mvp_tasks.perception.ggcnn import GGCNNPredictor
from mvp_tasks.perception.runtime import native_bf16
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


def _box_on_a_plane(rows: slice, cols: slice) -> np.ndarray:
    depth = np.full((480, 640), 0.40, np.float32)
    depth[rows, cols] = 0.36  # a box 4 cm tall seen from 0.4 m (433 px focal length)
    return depth


def _peak(predictor, depth):
    maps = predictor.predict(depth, intrinsics_from_fov(640, 480, np.deg2rad(58.0)))
    i, j = np.unravel_index(np.argmax(maps.quality), maps.quality.shape)
    return maps.crop.to_image(i, j), np.rad2deg(maps.angle_rad[i, j]), maps.width_px[i, j]


def _angle_off_deg(angle_deg: float, target_deg: float) -> float:
    d = abs(angle_deg - target_deg) % 180.0
    return min(d, 180.0 - d)


def test_quality_peaks_on_a_long_box_across_its_narrow_side(predictor):
    # 40 x 120 px: 3.7 cm across, 11 cm along, more than the gripper opens
    (row, col), angle_deg, width_px = _peak(predictor, _box_on_a_plane(slice(220, 260), slice(260, 380)))
    assert 220 <= row < 260 and 260 <= col < 380
    # the fingers close across the 40 px side: the finger axis is vertical in the image (90 deg)
    assert _angle_off_deg(angle_deg, 90.0) < 35.0
    assert 15.0 < width_px < 80.0


def test_quality_peaks_on_a_short_box_at_one_of_its_two_grasps(predictor):
    """40 x 60 px (3.7 x 5.5 cm): both sides fit the 7.2 cm opening, so 90 deg and 0 deg are
    both grasps. A network that regresses cos 2 phi and sin 2 phi can average the two into a
    diagonal that is neither: the sigmoid-head ResUNet shipped before 2026-12-15 (evening) did
    (44 deg); the one shipped since picks 94 deg, near the box's right end."""
    (row, col), angle_deg, _ = _peak(predictor, _box_on_a_plane(slice(220, 260), slice(290, 350)))
    assert 220 <= row < 260 and 290 <= col < 350
    assert min(_angle_off_deg(angle_deg, 90.0), _angle_off_deg(angle_deg, 0.0)) < 35.0


def test_all_nan_depth_gives_zero_quality(predictor):
    K = intrinsics_from_fov(640, 480, np.deg2rad(58.0))
    maps = predictor.predict(np.full((480, 640), np.nan, np.float32), K)
    assert maps.quality.max() == 0.0


def test_bf16_inference_agrees_with_fp32_on_the_shipped_resunet():
    depth = _box_on_a_plane(slice(220, 260), slice(260, 380))
    K = intrinsics_from_fov(640, 480, np.deg2rad(58.0))
    ref = GGCNNPredictor(network="resunet", num_threads=1, precision="fp32").predict(depth, K)
    bf16 = GGCNNPredictor(network="resunet", num_threads=1, precision="bf16").predict(depth, K)
    assert bf16.quality.dtype == np.float32 and bf16.quality.shape == ref.quality.shape
    assert not np.array_equal(bf16.quality, ref.quality)  # it did run in bfloat16
    # bfloat16 keeps 8 bits of mantissa: 0.08 at most here (a logit near 0, where the sigmoid is
    # steepest), and it moves 5 of 2,359 held-out hits (scripts/eval_ggcnn.py precision=bf16)
    assert np.abs(bf16.quality - ref.quality).max() < 0.1
    assert np.argmax(bf16.quality) == np.argmax(ref.quality)
    with pytest.raises(ValueError,
                       match=r"perception.precision must be one of \['fp32', 'bf16', 'auto'\], got 'fp16'"):
        GGCNNPredictor(network="resunet", precision="fp16")
    auto = GGCNNPredictor(network="resunet", num_threads=1, precision="auto")
    assert auto.precision == ("bf16" if native_bf16() else "fp32")


def test_the_hand_checkpoint_loads_and_its_card_scores_every_height_band_beside_its_ceiling():
    from mvp_tasks.perception.weights import WEIGHTS_DIR, load_weights

    net, card = load_weights(WEIGHTS_DIR / "resunet_hand.pt")
    recipe = card.data["recipes"][0]
    assert card.network == "resunet" and recipe["first_pile_seed"] == 4_000_000
    # drawn by the pick loop's rule as it stood, the fully open fallback (the card predates
    # opening_fallback), from heights weighted as the map weights its views
    drawn = ExecutionRule(**{"opening_fallback": "full", **recipe["execution_rule"]})
    assert drawn == replace(ExecutionRule(), opening_fallback="full") and recipe["height_density"] == "inverse_square"
    bands = card.metrics["test_iou_accuracy_by_camera_height_m"]
    ceiling = card.metrics["test_label_ceiling_iou_accuracy_by_camera_height_m"]
    assert set(bands) == set(ceiling) and len(bands) == 6
    for band, figures in bands.items():
        assert 0.0 <= figures["iou_accuracy"] <= ceiling[band]["iou_accuracy"] <= 1.0
        assert figures["images"] == ceiling[band]["images"] > 0
        # the hand figure (the gripper's jaw, peaks up to the border): the labels score every image
        assert 0.0 <= figures["iou_accuracy_hand"] <= ceiling[band]["iou_accuracy_hand"] == 1.0
    assert card.metrics["test_label_ceiling_iou_accuracy_hand"] == 1.0
