"""GG-CNN's depth pre-processing and output post-processing, as pure numpy/OpenCV functions.

Pre-processing follows the authors' code (Morrison et al., RSS 2018, Sec. V-A, and their
released ``process_depth_image``), in order:

1. a centre crop of ``crop_size`` x ``crop_size`` pixels of the depth image;
2. inpainting of invalid pixels (OpenCV's Navier-Stokes inpainting, radius 1, on a copy
   with a 1-pixel reflected border, scaled into [-1, 1] as OpenCV needs);
3. a resize to ``out_size`` x ``out_size`` (area averaging when shrinking);
4. subtracting the mean depth and clipping to +-1 (:func:`normalise_depth`).

Post-processing (:func:`postprocess`): the raw quality / angle / width outputs are smoothed
with Gaussian filters of sigma 2 / 1 / 1 pixels as in the MVP code, the angle is
phi = 0.5 * atan2(sin 2phi, cos 2phi) wrapped to [0, pi), and width is scaled back by the
150 px the authors divided it by for training.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

#: Widths were trained as width_px / 150 (GG-CNN's Cornell set-up); outputs are scaled back.
WIDTH_SCALE_PX = 150.0


@dataclass(frozen=True)
class CropTransform:
    """How network-output pixels map to pixels of the full depth image.

    The network sees the ``crop_size`` square whose top-left image pixel is
    (``row0``, ``col0``), resized to ``out_size``. Output pixel (i, j) covers image pixel
    centre (row0 + (i + 0.5) * scale - 0.5, col0 + (j + 0.5) * scale - 0.5) with
    ``scale = crop_size / out_size`` (OpenCV's pixel-centre convention for resizing); with
    no resize that is just (row0 + i, col0 + j).
    """

    row0: int
    col0: int
    crop_size: int
    out_size: int

    @property
    def scale(self) -> float:
        """Image pixels per output pixel."""
        return self.crop_size / self.out_size

    def to_image(self, rows, cols) -> tuple[np.ndarray, np.ndarray]:
        """Output-pixel (row, col) coordinates -> image-pixel (row, col) coordinates."""
        s = self.scale
        return (self.row0 + (np.asarray(rows, np.float64) + 0.5) * s - 0.5,
                self.col0 + (np.asarray(cols, np.float64) + 0.5) * s - 0.5)

    def to_output(self, rows, cols) -> tuple[np.ndarray, np.ndarray]:
        """Image-pixel (row, col) coordinates -> output-pixel (row, col) coordinates."""
        s = self.scale
        return ((np.asarray(rows, np.float64) - self.row0 + 0.5) / s - 0.5,
                (np.asarray(cols, np.float64) - self.col0 + 0.5) / s - 0.5)

    def image_grid(self) -> tuple[np.ndarray, np.ndarray]:
        """(rows, cols), each (out_size, out_size) float64: every output pixel's image pixel."""
        i = np.arange(self.out_size)
        rows, cols = self.to_image(i, i)
        return np.broadcast_to(rows[:, None], (self.out_size,) * 2), np.broadcast_to(
            cols[None, :], (self.out_size,) * 2)


@dataclass(frozen=True)
class PreprocessedDepth:
    """The network's view of one depth image.

    ``depth_m``: the cropped, inpainted, resized depth in metres (out_size, out_size);
    ``invalid``: where the input was NaN, infinite or <= 0, resized the same way (bool);
    ``crop``: the :class:`CropTransform` back to image pixels.
    """

    depth_m: np.ndarray
    invalid: np.ndarray
    crop: CropTransform

    @property
    def all_invalid(self) -> bool:
        return bool(self.invalid.all())


def centre_crop(image_shape: tuple[int, ...], crop_size: int, out_size: int) -> CropTransform:
    """The centred ``crop_size`` square of an image of ``image_shape`` (H, W)."""
    h, w = int(image_shape[0]), int(image_shape[1])
    if crop_size > min(h, w):
        raise ValueError(f"crop_size={crop_size} does not fit in a depth image of shape {(h, w)}; "
                         f"use crop_size <= {min(h, w)}")
    return CropTransform((h - crop_size) // 2, (w - crop_size) // 2, crop_size, out_size)


def invalid_mask(depth_m: np.ndarray) -> np.ndarray:
    """Pixels with no depth reading: NaN, infinite, or <= 0 (what depth cameras report)."""
    with np.errstate(invalid="ignore"):
        return ~(np.isfinite(depth_m) & (depth_m > 0))


def inpaint_depth(depth_m: np.ndarray, invalid: np.ndarray | None = None) -> np.ndarray:
    """Fill invalid pixels as the GG-CNN authors do (OpenCV Navier-Stokes, radius 1).

    Returns a float32 copy; an image with no valid pixel comes back as zeros, one with no
    invalid pixel unchanged.
    """
    depth = np.asarray(depth_m, dtype=np.float32)
    invalid = invalid_mask(depth) if invalid is None else invalid
    if not invalid.any():
        return depth.copy()
    if invalid.all():
        return np.zeros_like(depth)
    # OpenCV's inpainting misbehaves at the image border: work on a reflected 1-px border.
    padded = cv2.copyMakeBorder(np.where(invalid, np.float32(0), depth), 1, 1, 1, 1,
                                cv2.BORDER_REFLECT_101)
    mask = cv2.copyMakeBorder(invalid.astype(np.uint8), 1, 1, 1, 1, cv2.BORDER_REFLECT_101)
    scale = float(np.abs(padded).max())  # inpaint wants values in [-1, 1]
    filled = cv2.inpaint(padded / scale, mask, 1, cv2.INPAINT_NS)
    return filled[1:-1, 1:-1] * np.float32(scale)


def resize_square(image: np.ndarray, out_size: int, nearest: bool = False) -> np.ndarray:
    """Resize a square image to ``out_size``: area averaging when shrinking, else bilinear."""
    if image.shape[0] == out_size and image.shape[1] == out_size:
        return image
    if nearest:
        interpolation = cv2.INTER_NEAREST
    else:
        interpolation = cv2.INTER_AREA if image.shape[0] > out_size else cv2.INTER_LINEAR
    return cv2.resize(image, (out_size, out_size), interpolation=interpolation)


def preprocess_depth(depth_m: np.ndarray, crop_size: int = 300,
                     out_size: int = 300) -> PreprocessedDepth:
    """Steps 1-3 of GG-CNN's pre-processing: centre crop, inpaint, resize."""
    crop = centre_crop(depth_m.shape, crop_size, out_size)
    window = depth_m[crop.row0:crop.row0 + crop_size, crop.col0:crop.col0 + crop_size]
    invalid = invalid_mask(window)
    filled = inpaint_depth(window, invalid)
    depth = resize_square(filled, out_size)
    invalid = resize_square(invalid.astype(np.uint8), out_size, nearest=True).astype(bool)
    return PreprocessedDepth(np.ascontiguousarray(depth, dtype=np.float32), invalid, crop)


def normalise_depth(depth_m: np.ndarray) -> np.ndarray:
    """Step 4: depth minus its mean, clipped to [-1, 1] (float32), the network's input."""
    depth = np.asarray(depth_m, dtype=np.float32)
    return np.clip(depth - depth.mean(dtype=np.float64).astype(np.float32), -1.0, 1.0)


def gaussian_kernel_size(sigma: float, truncate: float = 4.0) -> int:
    """The kernel size of ``scipy.ndimage.gaussian_filter`` (radius round(truncate * sigma))."""
    return 2 * int(truncate * sigma + 0.5) + 1


def gaussian_blur(image: np.ndarray, sigma: float) -> np.ndarray:
    """``scipy.ndimage.gaussian_filter(image, sigma)`` (mode 'reflect') with OpenCV, faster."""
    if sigma <= 0:
        return image
    k = gaussian_kernel_size(sigma)
    return cv2.GaussianBlur(image, (k, k), sigmaX=sigma, sigmaY=sigma,
                            borderType=cv2.BORDER_REFLECT)


def wrap_angle_half_turn(angle_rad: np.ndarray) -> np.ndarray:
    """Angles in [-pi, pi) -> [0, pi) (float32), with arithmetic masks, which cost far less
    than ``np.mod`` or ``np.where`` on a whole map."""
    pi = np.float32(np.pi)
    a = np.asarray(angle_rad, dtype=np.float32)
    a = a + pi * (a < 0)
    return a - pi * (a >= pi)  # float32 rounding can land -1e-8 + pi on pi


@dataclass(frozen=True)
class PostprocessedMaps:
    """Smoothed maps in output pixels: quality >= 0 (above 1 where a linear quality head
    overshoots; :class:`~mvp_tasks.perception.ggcnn.GGCNNPredictor` clips it to [0, 1]),
    angle_rad [0, pi), width_px >= 0."""

    quality: np.ndarray
    angle_rad: np.ndarray
    width_px: np.ndarray


def postprocess(raw: np.ndarray, invalid: np.ndarray | None = None, sigma_quality: float = 2.0,
                sigma_angle: float = 1.0, sigma_width: float = 1.0,
                width_scale_px: float = WIDTH_SCALE_PX) -> PostprocessedMaps:
    """Raw network outputs (4, H, W) [quality, cos 2phi, sin 2phi, width] -> grasp maps.

    As the authors: quality is zeroed where the input had no depth, then every map is
    Gaussian-filtered (sigma 2 / 1 / 1 px on quality / angle / width). Quality is clipped
    below at 0 but not above, as in the authors' evaluation: a network trained with
    positive weighting puts much of a bin's grasps above 1, and a clip at 1 there would turn
    their ranking into ties that the peak search breaks in raster order. The angle is filtered
    through its doubled-angle vector (cos 2phi, sin 2phi) before phi = 0.5 atan2(.), which
    equals filtering phi where it is smooth and has no seam at phi = 0 = pi. Width comes
    back in output pixels (times ``width_scale_px``).
    """
    raw = np.asarray(raw, dtype=np.float32)
    if raw.ndim != 3 or raw.shape[0] != 4:
        raise ValueError(f"postprocess: raw must be (4, H, W), got shape {raw.shape}")
    quality = raw[0] * ~invalid if invalid is not None else raw[0].copy()
    quality = np.maximum(gaussian_blur(quality, sigma_quality), 0.0)
    cos2 = gaussian_blur(np.ascontiguousarray(raw[1]), sigma_angle)
    sin2 = gaussian_blur(np.ascontiguousarray(raw[2]), sigma_angle)
    angle = wrap_angle_half_turn(np.float32(0.5) * np.arctan2(sin2, cos2))
    width = gaussian_blur(np.ascontiguousarray(raw[3]) * np.float32(width_scale_px), sigma_width)
    return PostprocessedMaps(quality, angle, np.maximum(width, 0.0))
