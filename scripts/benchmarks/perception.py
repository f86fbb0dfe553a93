"""Per-frame cost of GG-CNN perception at 300 x 300 on 2 CPU threads, random weights.

Figures (milliseconds, medians over frames): pre-processing (crop + inpaint + resize +
normalise), forward, post-processing, and the whole ``predict``; plus the plain forward
with transposed convolutions, in NCHW and channels-last, that the fast path replaces, and
``predict`` on one thread. Then ``predict`` (2 threads and 1) and forward of the other
networks (``<network>_*``): GG-CNN2 and ResUNet, the network of the shipped default
checkpoint, each with its shipped checkpoint's quality activation; on CPUs with native
bfloat16 (AMX or AVX512-BF16), also their ``predict`` with ``precision="bf16"``.
The input is a 480 x 640 depth image of a bin-like scene with 5 % invalid pixels.
"""

from __future__ import annotations

import time

import numpy as np
import torch

from mvp_tasks.perception.ggcnn import GGCNNPredictor
from mvp_tasks.perception.networks import GGCNN, build_network
from mvp_tasks.perception.preprocessing import normalise_depth, postprocess
from mvp_tasks.perception.runtime import native_bf16
from mvp_tasks.perception.weights import default_weights_path, read_card

FRAMES_PER_REPEAT = 20
THREADS = 2
#: Networks timed after GG-CNN, by their config names.
OTHER_NETWORKS = ("ggcnn2", "resunet")


def _scene(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    h, w = 480, 640
    depth = np.full((h, w), 0.50, np.float32)
    rr, cc = np.mgrid[0:h, 0:w]
    for _ in range(12):
        r, c, s = rng.integers(120, 360), rng.integers(170, 470), rng.integers(15, 45)
        depth[(np.abs(rr - r) < s) & (np.abs(cc - c) < s * 0.7)] -= rng.uniform(0.02, 0.08)
    depth += rng.normal(0.0, 0.001, depth.shape).astype(np.float32)
    depth[rng.random(depth.shape) < 0.05] = np.nan
    K = np.array([[600.0, 0.0, w / 2], [0.0, 600.0, h / 2], [0.0, 0.0, 1.0]])
    return depth, K


def _median_ms(fn, frames: int) -> float:
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times) * 1e3)


def _warm_up(predictor: GGCNNPredictor, depth: np.ndarray, K: np.ndarray) -> None:
    for _ in range(5):  # oneDNN picks its kernels on the first calls
        predictor.predict(depth, K)


def _predict_1_thread_ms(predictor: GGCNNPredictor, depth: np.ndarray, K: np.ndarray,
                         frames: int) -> float:
    """``predict`` on one thread: no OpenMP workers to wake, which matters when other
    processes (the simulator, other jobs) share the cores."""
    torch.set_num_threads(1)
    predictor.predict(depth, K)
    try:
        return _median_ms(lambda: predictor.predict(depth, K), frames)
    finally:
        torch.set_num_threads(THREADS)


def run(repeats: int) -> dict[str, float]:
    """Median per-frame milliseconds over ``repeats`` x 20 frames."""
    torch.set_num_threads(THREADS)
    torch.manual_seed(0)
    depth, K = _scene(np.random.default_rng(0))
    net = GGCNN().eval()
    predictor = GGCNNPredictor.from_network(net, crop_size=300, out_size=300, precision="fp32")
    frames = repeats * FRAMES_PER_REPEAT
    _warm_up(predictor, depth, K)

    pre = predictor.preprocess(depth)
    raw = predictor.forward(pre.depth_m)
    x = torch.from_numpy(normalise_depth(pre.depth_m))[None, None]

    net_cl = GGCNN().eval().to(memory_format=torch.channels_last)
    net_cl.load_state_dict(net.state_dict())
    x_cl = x.contiguous(memory_format=torch.channels_last)

    def plain_forward():
        with torch.inference_mode():
            net(x)

    def plain_channels_last_forward():
        with torch.inference_mode():
            net_cl(x_cl)

    plain_forward()
    plain_channels_last_forward()
    figures = {
        "predict_ms": _median_ms(lambda: predictor.predict(depth, K), frames),
        "preprocess_ms": _median_ms(lambda: normalise_depth(predictor.preprocess(depth).depth_m),
                                    frames),
        "forward_ms": _median_ms(lambda: predictor.forward(pre.depth_m), frames),
        "postprocess_ms": _median_ms(lambda: postprocess(raw, pre.invalid), frames),
        "forward_plain_nchw_ms": _median_ms(plain_forward, max(frames // 4, 3)),
        "forward_plain_channels_last_ms": _median_ms(plain_channels_last_forward,
                                                     max(frames // 4, 3)),
        "threads": float(torch.get_num_threads()),
    }
    figures["predict_1_thread_ms"] = _predict_1_thread_ms(predictor, depth, K, frames)

    for name in OTHER_NETWORKS:
        shipped = read_card(default_weights_path(name))  # time each network as it ships
        other_net = build_network(name, shipped.quality_activation).eval()
        other = GGCNNPredictor.from_network(other_net, crop_size=300, out_size=300, precision="fp32")
        _warm_up(other, depth, K)
        figures[f"{name}_predict_ms"] = _median_ms(lambda p=other: p.predict(depth, K), frames)
        figures[f"{name}_forward_ms"] = _median_ms(lambda p=other: p.forward(pre.depth_m), frames)
        figures[f"{name}_predict_1_thread_ms"] = _predict_1_thread_ms(other, depth, K, frames)
        if native_bf16():
            fast = GGCNNPredictor.from_network(other_net, crop_size=300, out_size=300, precision="bf16")
            _warm_up(fast, depth, K)
            figures[f"{name}_predict_bf16_ms"] = _median_ms(lambda p=fast: p.predict(depth, K), frames)
            figures[f"{name}_predict_bf16_1_thread_ms"] = _predict_1_thread_ms(fast, depth, K, frames)
    return figures
