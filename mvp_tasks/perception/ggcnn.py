"""The GG-CNN grasp predictor: depth image in, pixelwise grasp maps out.

    predictor = GGCNNPredictor()                         # the shipped checkpoint
    predictor = GGCNNPredictor(weights="epoch_29_model.hdf5")   # the authors' Keras file
    maps = predictor.predict(depth_m, K)                 # a GraspPrediction

``maps`` is a :class:`~mvp_tasks.interfaces.GraspMaps` over the network's output grid
(``out_size`` square, the centre ``crop_size`` square of the image), with:

- ``quality`` in [0, 1] (0 where the input had no depth);
- ``angle_rad`` in [0, pi): the finger (closing) axis in the image, measured from the
  +col axis towards -row (GG-CNN / Cornell convention, counter-clockwise as displayed).
  In the OpenCV camera frame (x right, y down, z forward) the axis is
  (cos phi, -sin phi, 0): see :func:`finger_axis_camera`;
- ``width_px``: the opening in pixels of the *full image* (already times ``crop.scale``);
- ``depth_m``: the inpainted depth the network saw, metres, on the same grid;
- ``valid``: where the input had depth; and
- ``crop``: the :class:`CropTransform` from output pixels to image pixels, so
  ``rows, cols = maps.crop.image_grid()`` gives every output pixel's image coordinates
  and ``maps.camera_points(K)`` deprojects the whole grid.

Widths convert to metres with :func:`width_px_to_m` (pinhole: w_m = w_px * z / f).
Pipeline and numbers: Morrison, Corke, Leitner, RSS 2018 (GG-CNN) and ICRA 2019 (MVP).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from mvp_tasks.interfaces import GraspMaps
from mvp_tasks.perception.networks import NETWORKS, inference_network
from mvp_tasks.perception.preprocessing import (
    CropTransform,
    PreprocessedDepth,
    normalise_depth,
    postprocess,
    preprocess_depth,
)
from mvp_tasks.perception.runtime import autocast, resolve_precision, retain_freed_memory
from mvp_tasks.perception.weights import (
    DEFAULT_NETWORK,
    WeightCard,
    default_weights_path,
    load_weights,
)
from mvp_tasks.validation import (
    check_bool,
    check_int,
    check_nonnegative,
    check_optional_choice,
    check_optional_int,
)

__all__ = ["CropTransform", "GGCNNPredictor", "GraspPrediction", "finger_axis_camera",
           "width_px_to_m"]


@dataclass(frozen=True)
class GraspPrediction(GraspMaps):
    """:class:`GraspMaps` on the crop grid, plus what callers need to deproject it."""

    depth_m: np.ndarray
    valid: np.ndarray
    crop: CropTransform

    def camera_points(self, K: np.ndarray) -> np.ndarray:
        """(H, W, 3) points in the OpenCV camera frame (metres) of every output pixel."""
        K = _check_intrinsics(K)
        rows, cols = self.crop.image_grid()
        z = self.depth_m.astype(np.float64)
        x = (cols - K[0, 2]) * z / K[0, 0]
        y = (rows - K[1, 2]) * z / K[1, 1]
        return np.stack([x, y, z], axis=-1).astype(np.float32)

    def width_m(self, K: np.ndarray) -> np.ndarray:
        """(H, W) grasp opening in metres at each pixel's depth."""
        return width_px_to_m(self.width_px, self.depth_m, K, angle_rad=self.angle_rad)


def width_px_to_m(width_px, depth_m, K: np.ndarray, scale: float = 1.0, angle_rad=None):
    """Grasp opening in metres from pixels: w_px * scale * depth / f (pinhole camera).

    ``scale`` converts ``width_px`` to image pixels (``crop.scale`` for widths in output
    pixels; 1 for :class:`GraspPrediction` widths). When fx != fy the focal length along
    the finger axis ``angle_rad`` is used (exact), or sqrt(fx * fy) without an angle.
    float32 arrays are computed in float32 (the pick loop converts 90,000 pixels a frame);
    anything else in float64, returned as float32 arrays or a float.
    """
    K = _check_intrinsics(K)
    fx, fy = K[0, 0], K[1, 1]
    single = (isinstance(width_px, np.ndarray) and width_px.dtype == np.float32
              and isinstance(depth_m, np.ndarray) and depth_m.dtype == np.float32)
    dtype = np.float32 if single else np.float64
    w = np.asarray(width_px, dtype) * np.asarray(depth_m, dtype)
    if scale != 1.0:
        w = w * dtype(scale)
    if fx == fy:
        out = w / dtype(fx)
    elif angle_rad is None:
        out = w / dtype(np.sqrt(fx * fy))
    else:
        a = np.asarray(angle_rad, dtype)
        out = w * np.hypot(np.cos(a) / dtype(fx), np.sin(a) / dtype(fy))
    return out.astype(np.float32, copy=False) if isinstance(out, np.ndarray) else float(out)


def finger_axis_camera(angle_rad) -> np.ndarray:
    """Unit finger axis (..., 3) in the OpenCV camera frame for image angles ``angle_rad``.

    Image rows grow with camera y, columns with x, so the image direction
    (d_row, d_col) = (-sin phi, cos phi) is (cos phi, -sin phi, 0) in the camera frame.
    """
    a = np.asarray(angle_rad, np.float64)
    return np.stack([np.cos(a), -np.sin(a), np.zeros_like(a)], axis=-1)


def _check_intrinsics(K) -> np.ndarray:
    K = np.asarray(K, dtype=np.float64)
    if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise ValueError(f"K must be a finite (3, 3) intrinsics matrix with fx, fy > 0, got "
                         f"{np.array2string(K, precision=3)}")
    return K


def _check_depth(depth_m) -> np.ndarray:
    if not isinstance(depth_m, np.ndarray):
        raise ValueError(f"depth_m must be a numpy array in metres, got {type(depth_m).__name__}")
    if not np.issubdtype(depth_m.dtype, np.floating):
        raise ValueError(f"depth_m must be floating point in metres (NaN where invalid), got "
                         f"dtype {depth_m.dtype}; convert millimetre images with depth / 1000")
    if depth_m.ndim == 3 and depth_m.shape[-1] == 1:
        depth_m = depth_m[..., 0]
    if depth_m.ndim != 2:
        raise ValueError(f"depth_m must be (H, W) or (H, W, 1), got shape {depth_m.shape}")
    return depth_m


class GGCNNPredictor:
    """GG-CNN with the authors' pre- and post-processing; a ``GraspPredictor``.

    ``weights``: None for the shipped checkpoint of ``network``
    (``mvp_tasks/perception/weights/<network>_clutter.pt``; ``network`` None: the default,
    ResUNet), a ``.pt`` checkpoint with its ``.json`` card, or the authors' Keras ``.hdf5``
    (GG-CNN); with a path the network is the one its card names, and ``network``, if
    given, must agree. ``crop_size``: the centre square of
    the depth image the network sees; ``out_size``: the network input (must equal the
    card's ``input_size``). ``num_threads`` sets torch's (process-wide) CPU threads.
    ``sigma_*``: the post-processing Gaussian filters, output pixels. ``retain_heap``:
    keep freed memory in the process heap (glibc ``mallopt``, process-wide), so that a frame
    does not page-fault and zero its large temporaries again; see :mod:`.runtime`. ``precision``: ``"fp32"``,
    ``"bf16"`` (the forward pass in bfloat16 autocast, its weights stored in bfloat16 so that
    it does not cast them at every frame; faster only where
    :func:`~.runtime.native_bf16`; the post-processing stays float32) or ``"auto"``
    (bf16 where the CPU has native bfloat16, else fp32: :func:`~.runtime.resolve_precision`);
    ``self.precision`` is the one used. ``trace``: run the network traced with TorchScript,
    once per input shape (the same outputs, without Python's call of each module); false: eager.
    Weights load here, never at import; a missing file raises ``FileNotFoundError``.
    """

    def __init__(self, weights: str | None = None, network: str | None = None, crop_size: int = 300,
                 out_size: int = 300, num_threads: int | None = None, device: str = "cpu",
                 sigma_quality: float = 2.0, sigma_angle: float = 1.0,
                 sigma_width: float = 1.0, retain_heap: bool = True, precision: str = "auto",
                 trace: bool = True) -> None:
        check_optional_choice("perception.network", network, sorted(NETWORKS))
        if weights is None:
            network = network or DEFAULT_NETWORK
            path = default_weights_path(network)
            if not path.is_file():
                raise FileNotFoundError(
                    f"no shipped {network} checkpoint at {path} yet. Train one with "
                    f"`python scripts/train_ggcnn.py data_dir=<folder of shards> "
                    f"output={path}` (shards from scripts/make_grasp_dataset.py), or pass "
                    f"perception.weights=PATH (.pt with its .json card, or the authors' .hdf5)")
        else:
            path = Path(weights).expanduser()
        net, card = load_weights(path)
        if network is not None and card.network != network:
            raise ValueError(f"perception.network={network!r} but the weights {path} are for network "
                             f"{card.network!r}; set perception.network=null or to {card.network!r}")
        self._configure(net, card, crop_size, out_size, num_threads, device,
                        (sigma_quality, sigma_angle, sigma_width), retain_heap, str(path), precision, trace)

    @classmethod
    def from_network(cls, net: nn.Module, card: WeightCard | None = None, crop_size: int = 300,
                     out_size: int = 300, num_threads: int | None = None, device: str = "cpu",
                     sigmas: tuple[float, float, float] = (2.0, 1.0, 1.0),
                     retain_heap: bool = True, precision: str = "auto", trace: bool = True) -> GGCNNPredictor:
        """A predictor around an in-memory network (e.g. random weights for benchmarks)."""
        self = cls.__new__(cls)
        card = card or WeightCard(network=getattr(net, "name", "ggcnn"), input_size=out_size,
                                  quality_activation=getattr(net, "quality_activation", "none"))
        self._configure(net, card, crop_size, out_size, num_threads, device, sigmas,
                        retain_heap, None, precision, trace)
        return self

    def _configure(self, net: nn.Module, card: WeightCard, crop_size: int, out_size: int,
                   num_threads: int | None, device: str, sigmas: tuple[float, float, float],
                   retain_heap: bool, weights_path: str | None, precision: str, trace: bool) -> None:
        crop_size = check_int("perception.crop_size", crop_size, 1)
        out_size = check_int("perception.out_size", out_size, 1)
        if out_size % net.size_multiple:
            raise ValueError(f"perception.out_size must be a multiple of {net.size_multiple} for "
                             f"{card.network}, got {out_size}")
        if out_size != card.input_size:
            raise ValueError(f"perception.out_size must be the input_size={card.input_size} the weights "
                             f"were trained at (see their card), got {out_size}")
        num_threads = check_optional_int("perception.num_threads", num_threads, 1)
        if num_threads is not None:
            torch.set_num_threads(num_threads)
        precision = resolve_precision(precision, device, field="perception.precision")
        for name, sigma in zip(("sigma_quality", "sigma_angle", "sigma_width"), sigmas):
            check_nonnegative(f"perception.{name}", sigma)
        check_bool("perception.retain_heap", retain_heap)
        self.card = card
        self.crop_size, self.out_size = int(crop_size), int(out_size)
        self.device = torch.device(device)
        self.sigmas = tuple(float(s) for s in sigmas)
        self.weights_path = weights_path
        self.precision = precision
        self.network = inference_network(net).to(self.device)
        if precision == "bf16":  # what the autocast would cast them to at every call
            self.network = self.network.to(torch.bfloat16)
        self.trace = check_bool("perception.trace", trace)
        self._traced: dict[tuple[int, ...], torch.jit.ScriptModule] = {}
        if retain_heap and self.device.type == "cpu":
            retain_freed_memory()

    def preprocess(self, depth_m: np.ndarray) -> PreprocessedDepth:
        """Validated depth -> cropped, inpainted, resized depth (steps 1-3)."""
        return preprocess_depth(_check_depth(depth_m), self.crop_size, self.out_size)

    def forward(self, depth_m: np.ndarray) -> np.ndarray:
        """Raw network outputs (4, H, W) for a pre-processed depth map (metres)."""
        x = torch.from_numpy(normalise_depth(depth_m))[None, None].to(self.device)
        x = x.contiguous(memory_format=torch.channels_last)
        with torch.inference_mode(), autocast(self.precision):
            out = (self._traced_network(x) if self.trace else self.network)(x)[0]
            return out.float().contiguous().cpu().numpy()

    def _traced_network(self, x: torch.Tensor) -> torch.jit.ScriptModule:
        """The network traced (TorchScript) for inputs shaped like ``x``, once per shape: the
        same operators as the eager network, so the same outputs (``tests/core/test_ggcnn.py``),
        without Python's call of each module. Called inside the
        forward pass's inference mode and autocast, which the trace records. torch 2.13 calls
        ``torch.jit.trace`` deprecated (for ``torch.compile``, whose fused kernels would change
        the outputs' last bits); ``trace=False`` runs the network eagerly."""
        key = tuple(x.shape)
        traced = self._traced.get(key)
        if traced is None:
            with warnings.catch_warnings():  # the input's shape check runs here, at tracing
                warnings.simplefilter("ignore", torch.jit.TracerWarning)
                warnings.filterwarnings("ignore", r"`torch\.jit\.trace", DeprecationWarning)
                traced = self._traced[key] = torch.jit.trace(self.network, x, check_trace=False)
        return traced

    def predict(self, depth_m: np.ndarray, K: np.ndarray) -> GraspPrediction:
        """Grasp maps for one depth image (metres, NaN or 0 where invalid).

        Raises ``ValueError`` for a non-float, non-2-D or too small depth image or a bad K;
        an image with no valid pixel gives maps of quality 0.
        """
        _check_intrinsics(K)
        pre = self.preprocess(depth_m)
        shape = pre.depth_m.shape
        if pre.all_invalid:
            zeros = np.zeros(shape, np.float32)
            return GraspPrediction(zeros, zeros.copy(), zeros.copy(), np.full(shape, np.nan,
                                   np.float32), ~pre.invalid, pre.crop)
        raw = self.forward(pre.depth_m)
        maps = postprocess(raw, pre.invalid, *self.sigmas, width_scale_px=self.card.width_scale_px)
        width_image_px = maps.width_px * np.float32(pre.crop.scale)
        quality = np.minimum(maps.quality, np.float32(1.0))  # GraspMaps.quality is in [0, 1]
        return GraspPrediction(quality, maps.angle_rad, width_image_px, pre.depth_m,
                               ~pre.invalid, pre.crop)
