"""The GG-CNN predictor (pre- and post-processing, maps on the crop, widths), the authors' Keras
GG-CNN and the bfloat16 path; the networks and their weights are in test_networks.py."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import torch

from mvp_tasks.interfaces import GraspMaps, GraspPredictor
from mvp_tasks.perception.ggcnn import (
    GGCNNPredictor,
    GraspPrediction,
    finger_axis_camera,
    width_px_to_m,
)
from mvp_tasks.perception.networks import GGCNN, build_network, inference_network
from mvp_tasks.perception.weights import WeightCard, save_weights

REPO = Path(__file__).resolve().parents[2]
K = np.array([[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]])


def _keras_reference() -> Path | None:
    folder = Path(os.environ.get("MVP_KERAS_REFERENCE",
                                 REPO.parent / "shared" / "reference" / "ggcnn_cornell_keras"))
    return folder if (folder / "epoch_29_model.hdf5").is_file() else None


KERAS = _keras_reference()
needs_keras = pytest.mark.skipif(KERAS is None, reason="Keras GG-CNN reference not present "
                                 "(set MVP_KERAS_REFERENCE to its folder)")


def _box_scene(h: int = 480, w: int = 640) -> tuple[np.ndarray, tuple[slice, slice]]:
    depth = np.full((h, w), 0.50, np.float32)
    box = (slice(h // 2 - 30, h // 2 + 30), slice(w // 2 - 20, w // 2 + 20))
    depth[box] = 0.46
    return depth, box


# --- the predictor ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def predictor(net) -> GGCNNPredictor:
    return GGCNNPredictor.from_network(net, crop_size=300, out_size=300)


def test_predictor_is_a_grasp_predictor_and_returns_maps_on_the_crop(predictor):
    depth, _ = _box_scene()
    depth[100:110, 300:340] = np.nan
    maps = predictor.predict(depth, K)
    assert isinstance(predictor, GraspPredictor)
    assert isinstance(maps, GraspMaps) and isinstance(maps, GraspPrediction)
    for a in (maps.quality, maps.angle_rad, maps.width_px, maps.depth_m):
        assert a.shape == (300, 300) and a.dtype == np.float32 and np.all(np.isfinite(a))
    assert maps.quality.min() >= 0 and maps.quality.max() <= 1
    assert maps.angle_rad.min() >= 0 and maps.angle_rad.max() < np.pi
    assert maps.width_px.min() >= 0
    assert (maps.crop.row0, maps.crop.col0, maps.crop.scale) == (90, 170, 1.0)
    # the holes (image rows 100-109, cols 300-339) are invalid output pixels rows 10-19
    assert not maps.valid[10:20, 130:170].any() and maps.valid.sum() == 300 * 300 - 400


def test_predictor_crop_and_resize_scale_widths_to_image_pixels(net):
    depth, _ = _box_scene()
    p1 = GGCNNPredictor.from_network(net, crop_size=240, out_size=240)
    p2 = GGCNNPredictor.from_network(net, crop_size=480, out_size=240)
    m1, m2 = p1.predict(depth, K), p2.predict(depth, K)
    assert m2.crop.scale == 2.0 and m1.crop.scale == 1.0
    raw = p2.forward(p2.preprocess(depth).depth_m)
    # width_px is in image pixels: output-pixel width x crop scale
    from mvp_tasks.perception.preprocessing import postprocess

    expected = postprocess(raw, p2.preprocess(depth).invalid).width_px * 2.0
    np.testing.assert_allclose(m2.width_px, expected, rtol=1e-6)
    rows, cols = m2.crop.image_grid()
    assert rows[0, 0] == 0.5 and cols[0, 0] == 80.5


def test_camera_points_and_width_in_metres(predictor):
    depth, _ = _box_scene()
    maps = predictor.predict(depth, K)
    pts = maps.camera_points(K)
    # output pixel (150, 150) is image pixel (240, 320) = the principal point
    np.testing.assert_allclose(pts[150, 150], [0.0, 0.0, 0.46], atol=1e-6)
    np.testing.assert_allclose(pts[150, 160, 0], 10 * 0.46 / 600, rtol=1e-5)
    assert width_px_to_m(60.0, 0.5, K) == pytest.approx(0.05)
    assert width_px_to_m(30.0, 0.5, K, scale=2.0) == pytest.approx(0.05)
    K2 = K.copy()
    K2[1, 1] = 300.0
    assert width_px_to_m(60.0, 0.5, K2, angle_rad=np.pi / 2) == pytest.approx(0.1)  # along rows
    assert width_px_to_m(60.0, 0.5, K2, angle_rad=0.0) == pytest.approx(0.05)  # along columns
    assert width_px_to_m(60.0, 0.5, K2) == pytest.approx(60.0 * 0.5 / np.sqrt(600.0 * 300.0))
    # float32 maps stay float32, exactly w * z / f in single precision (the pick loop's path)
    w32, z32 = np.array([37.3, 12.1], np.float32), np.array([0.41, 0.287], np.float32)
    out = width_px_to_m(w32, z32, K)
    assert out.dtype == np.float32
    np.testing.assert_array_equal(out, w32 * z32 / np.float32(600.0))
    np.testing.assert_allclose(maps.width_m(K), maps.width_px * maps.depth_m / 600, rtol=1e-5)
    np.testing.assert_allclose(finger_axis_camera([0.0, np.pi / 2]), [[1, 0, 0], [0, -1, 0]],
                               atol=1e-12)


def test_predictor_clips_an_overshooting_linear_quality_head_to_one():
    net = GGCNN().eval()
    with torch.no_grad():
        net.heads.bias[0] = 3.0  # quality 3 everywhere the weights leave it
        net.heads.weight[0] = 0.0
    depth, _ = _box_scene()
    depth[200:210, 300:340] = np.nan
    maps = GGCNNPredictor.from_network(net).predict(depth, K)
    assert maps.quality.max() == 1.0 and (maps.quality == 1.0).mean() > 0.9  # raw 3 -> 1
    assert maps.quality[115, 150] < 0.1  # mid-hole (image row 205, col 320): the blur leaks 0.04


def test_all_invalid_depth_gives_quality_zero(predictor):
    for bad in (np.full((480, 640), np.nan, np.float32), np.zeros((480, 640), np.float64)):
        maps = predictor.predict(bad, K)
        assert maps.quality.shape == (300, 300) and np.all(maps.quality == 0)
        assert not maps.valid.any()


@pytest.mark.parametrize("depth,match", [
    (np.zeros((480, 640), np.uint16), "dtype uint16"),
    (np.zeros((2, 480, 640), np.float32), "shape"),
    (np.zeros((200, 640), np.float32), "crop_size=300"),
    ([[0.5]], "numpy array"),
])
def test_bad_depth_raises_a_clear_value_error(predictor, depth, match):
    with pytest.raises(ValueError, match=match):
        predictor.predict(depth, K)


def test_bad_intrinsics_and_config_raise(net, predictor):
    with pytest.raises(ValueError, match="intrinsics"):
        predictor.predict(np.ones((480, 640), np.float32), np.eye(2))
    with pytest.raises(ValueError, match="perception.out_size must be a multiple of 12 for ggcnn, got 100"):
        GGCNNPredictor.from_network(net, out_size=100)
    with pytest.raises(ValueError, match=r"perception.out_size must be the input_size=300 .*got 240"):
        GGCNNPredictor.from_network(net, card=WeightCard(), out_size=240)
    with pytest.raises(ValueError, match="perception.crop_size must be an integer >= 1, got 0"):
        GGCNNPredictor.from_network(net, crop_size=0)


def test_predictor_loads_a_checkpoint_by_path_and_from_the_hydra_config(tmp_path, net):
    from hydra import compose, initialize_config_dir
    from hydra.utils import instantiate

    path = save_weights(net, tmp_path / "ggcnn_test.pt", WeightCard())
    with initialize_config_dir(config_dir=str(REPO / "conf" / "perception"), version_base=None):
        cfg = compose(config_name="ggcnn", overrides=[f"weights={path}"])
    predictor = instantiate(cfg)
    assert isinstance(predictor, GGCNNPredictor) and predictor.weights_path == str(path)
    depth, _ = _box_scene()
    ref = GGCNNPredictor.from_network(net).predict(depth, K)
    np.testing.assert_allclose(predictor.predict(depth, K).quality, ref.quality, atol=1e-6)
    with pytest.raises(ValueError, match="perception.network='ggcnn2' but the weights"):
        GGCNNPredictor(weights=str(path), network="ggcnn2")


# --- the authors' Keras GG-CNN -------------------------------------------------------------

@pytest.fixture(scope="module")
def keras_net() -> GGCNN:
    from mvp_tasks.perception.keras_import import load_keras_ggcnn

    return load_keras_ggcnn(KERAS / "epoch_29_model.hdf5")


@needs_keras
def test_keras_import_layer_shapes(keras_net):
    shapes = {k: tuple(v.shape) for k, v in keras_net.state_dict().items()}
    assert shapes == {
        "conv1.weight": (32, 1, 9, 9), "conv1.bias": (32,),
        "conv2.weight": (16, 32, 5, 5), "conv2.bias": (16,),
        "conv3.weight": (8, 16, 3, 3), "conv3.bias": (8,),
        "convt1.weight": (8, 8, 3, 3), "convt1.bias": (8,),
        "convt2.weight": (8, 16, 5, 5), "convt2.bias": (16,),
        "convt3.weight": (16, 32, 9, 9), "convt3.bias": (32,),
        "heads.weight": (4, 32, 2, 2), "heads.bias": (4,)}


@needs_keras
@pytest.mark.parametrize("fast", [False, True])
def test_keras_import_matches_keras_outputs(keras_net, fast):
    ref = np.load(KERAS / "keras_outputs.npz")
    net = inference_network(keras_net) if fast else keras_net
    with torch.inference_mode():
        out = net(torch.from_numpy(ref["input"][:, None].astype(np.float32))).numpy()
    assert np.all(np.isfinite(out))
    for i, name in enumerate(("pos_out", "cos_out", "sin_out", "width_out")):
        np.testing.assert_allclose(out[:, i], ref[name], atol=1e-4, rtol=0, err_msg=name)


@needs_keras
def test_keras_ggcnn_puts_the_quality_peak_on_a_box(keras_net):
    predictor = GGCNNPredictor(weights=str(KERAS / "epoch_29_model.hdf5"))
    assert predictor.card.source == "keras"
    depth, (rows, cols) = _box_scene()
    depth[np.random.default_rng(0).random(depth.shape) < 0.02] = np.nan
    maps = predictor.predict(depth, K)
    r, c = np.unravel_index(np.argmax(maps.quality), maps.quality.shape)
    img_r, img_c = maps.crop.to_image(r, c)
    assert rows.start <= img_r < rows.stop and cols.start <= img_c < cols.stop
    assert maps.quality.max() > 0.3


def test_keras_import_rejects_a_missing_or_foreign_file(tmp_path):
    from mvp_tasks.perception.keras_import import load_keras_ggcnn

    with pytest.raises(FileNotFoundError):
        load_keras_ggcnn(tmp_path / "none.hdf5")
    h5py = pytest.importorskip("h5py")
    with h5py.File(tmp_path / "empty.hdf5", "w") as f:
        f.attrs["model_config"] = '{"config": {"layers": []}}'
    with pytest.raises(ValueError, match="not a GG-CNN"):
        load_keras_ggcnn(tmp_path / "empty.hdf5")


def test_resolve_precision_names_the_choices_and_keeps_bf16_on_the_cpu():
    from mvp_tasks.perception.runtime import native_bf16, resolve_precision

    assert resolve_precision("fp32") == "fp32" and resolve_precision("bf16") == "bf16"
    assert resolve_precision("auto") == ("bf16" if native_bf16() else "fp32")
    assert resolve_precision("auto", "cuda") == "fp32"
    with pytest.raises(ValueError, match=r"precision='bf16' is for device='cpu', got device='cuda'"):
        resolve_precision("bf16", "cuda")
    with pytest.raises(ValueError, match=r"precision must be one of \['fp32', 'bf16', 'auto'\], got 'half'"):
        resolve_precision("half")


@pytest.mark.parametrize("name", ["ggcnn", "ggcnn2", "resunet"])
def test_bf16_predictor_computes_exactly_what_a_bf16_autocast_forward_does(name):
    """precision='bf16' stores the weights in bfloat16 instead of letting the autocast cast them
    at every frame: the raw outputs must be the same numbers."""
    from mvp_tasks.perception.preprocessing import normalise_depth
    from mvp_tasks.perception.runtime import autocast

    torch.manual_seed(3)
    net = build_network(name, "sigmoid")
    predictor = GGCNNPredictor.from_network(net, precision="bf16")
    reference = inference_network(net)
    rng = np.random.default_rng(3)
    for _ in range(3):
        depth = (0.45 + 0.05 * rng.standard_normal((300, 300))).astype(np.float32)
        x = torch.from_numpy(normalise_depth(depth))[None, None]
        with torch.inference_mode(), autocast("bf16"):
            expected = reference(x.contiguous(memory_format=torch.channels_last))[0].float().numpy()
        np.testing.assert_array_equal(predictor.forward(depth), expected)


@pytest.mark.parametrize("name", ["ggcnn", "ggcnn2", "resunet"])
@pytest.mark.parametrize("precision", ["fp32", "bf16"])
def test_traced_network_gives_the_eager_networks_outputs(name, precision):
    """trace=True (the default) runs the network through TorchScript: the same operators, so
    the same raw outputs to the bit, at every frame and for a second input size."""
    torch.manual_seed(5)
    net = build_network(name, "sigmoid" if name == "resunet" else "none")
    traced = GGCNNPredictor.from_network(net, precision=precision)
    eager = GGCNNPredictor.from_network(net, precision=precision, trace=False)
    rng = np.random.default_rng(5)
    for size in (300, 312):
        for _ in range(2):
            depth = (0.45 + 0.05 * rng.standard_normal((size, size))).astype(np.float32)
            np.testing.assert_array_equal(traced.forward(depth), eager.forward(depth))
    assert sorted(traced._traced) == [(1, 1, 300, 300), (1, 1, 312, 312)] and not eager._traced


def test_traced_network_still_checks_its_input_size():
    predictor = GGCNNPredictor.from_network(build_network("ggcnn2"))
    with pytest.raises(ValueError, match=r"multiples of 4, got \(301, 301\)"):
        predictor.forward(np.full((301, 301), 0.4, np.float32))
    with pytest.raises(ValueError, match="perception.trace must be true or false, got 'yes'"):
        GGCNNPredictor.from_network(build_network("ggcnn2"), trace="yes")


@pytest.mark.parametrize(("precision", "atol"), [("fp32", 1e-5), ("bf16", 2e-2)])
def test_torch_threads_change_the_outputs_by_rounding_at_most(precision, atol):
    """One thread or two give the same raw outputs up to rounding (outputs of order 1; bfloat16
    keeps 8 bits). Not to the bit: on ATen's AVX2 kernels the float32 sums split across threads
    round differently (about 60 % of the outputs, by under 1e-6), and a pile diverges on any
    difference, so records are reproducible at one ``experiment.torch_threads`` only."""
    torch.manual_seed(7)
    predictor = GGCNNPredictor.from_network(build_network("resunet"), precision=precision)
    depth = (0.45 + 0.05 * np.random.default_rng(7).standard_normal((300, 300))).astype(np.float32)
    threads = torch.get_num_threads()
    try:
        outputs = []
        for n in (1, 2):
            torch.set_num_threads(n)
            outputs.append(predictor.forward(depth))
    finally:
        torch.set_num_threads(threads)
    np.testing.assert_allclose(outputs[0], outputs[1], rtol=0, atol=atol)
