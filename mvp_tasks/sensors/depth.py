"""Depth sensor models: the camera's geometry and what it does to a perfect depth image.

``IdealDepth`` returns the renderer's depth. ``D435Depth`` adds a seeded model of an Intel
RealSense D435 (the paper's camera): stereo depth noise that grows with the square of the
depth (sigma_z = z^2 * sigma_disparity / (f * baseline)), invalid pixels along depth
discontinuities (stereo edges), a little random dropout, NaN outside the valid range, and
the losses of black, transparent and specular surfaces (``sensors.materials``) where the frame
says which pixels show them.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from mvp_tasks.sensors.camera import intrinsics_from_fov
from mvp_tasks.sensors.materials import MaterialLosses, PixelSurfaces
from mvp_tasks.validation import (
    check_below,
    check_fraction,
    check_in_range,
    check_int,
    check_nonnegative,
    check_positive,
)


@dataclass
class IdealDepth:
    """A perfect depth camera: D435-like geometry, exact depth. NaN only outside the range."""

    width: int = 640
    height: int = 480
    fov_y_deg: float = 58.0
    min_range_m: float = 0.01
    max_range_m: float = 10.0

    def __post_init__(self) -> None:
        check_int("sensor.width", self.width, 16, 4096)
        check_int("sensor.height", self.height, 16, 4096)
        check_in_range("sensor.fov_y_deg", self.fov_y_deg, 1.0, 150.0, "deg")
        check_nonnegative("sensor.min_range_m", self.min_range_m)
        check_below("sensor.min_range_m", self.min_range_m, "sensor.max_range_m", self.max_range_m)
        self.reseed(0)

    @property
    def fov_y_rad(self) -> float:
        return float(np.deg2rad(self.fov_y_deg))

    @property
    def K(self) -> np.ndarray:
        return intrinsics_from_fov(self.width, self.height, self.fov_y_rad)

    def reseed(self, seed: int) -> None:
        """Restart the noise stream (called at every reset with the episode's seed)."""
        self._rng = np.random.default_rng(seed)

    def apply(self, depth_m: np.ndarray, surfaces: PixelSurfaces | None = None) -> np.ndarray:
        """Sensor output (float32, NaN where invalid) for a perfect depth image; ``surfaces`` (the
        pixels' materials, for the models that use them) is ignored: every surface reads true."""
        return self._clip_range(np.array(depth_m, dtype=np.float32))

    def _clip_range(self, depth: np.ndarray) -> np.ndarray:
        """``depth`` with NaN outside [min_range_m, max_range_m], in place."""
        depth[~((depth >= self.min_range_m) & (depth <= self.max_range_m))] = np.nan
        return depth


@dataclass
class D435Depth(IdealDepth):
    """Intel RealSense D435-like: 640 x 480, 58 deg vertical FOV, stereo noise and edge dropout.

    ``disparity_noise_px``: subpixel disparity noise (the D435 spec is ~0.08 px);
    ``baseline_m``: the stereo baseline (50 mm); ``stereo_focal_px``: the IR cameras' focal
    length at this resolution (~ 385 px at 640 x 480); ``edge_threshold_m``: a pixel whose
    3 x 3 neighbourhood spans more depth than this is on a discontinuity and invalid with
    probability ``edge_dropout``; ``random_dropout``: the fraction of other pixels lost.
    ``black_half_range_m``, ``black_spread``, ``transparent_dropout``, ``specular_angle_deg`` and
    ``specular_dropout``: the losses of challenging surfaces (``sensors.materials``), drawn from a
    stream of their own, so a frame without them reads exactly as it would without this model.
    """

    min_range_m: float = 0.15
    max_range_m: float = 3.0
    disparity_noise_px: float = 0.08
    baseline_m: float = 0.050
    stereo_focal_px: float = 385.0
    edge_threshold_m: float = 0.01
    edge_dropout: float = 0.6
    random_dropout: float = 0.002
    black_half_range_m: float = MaterialLosses.black_half_range_m
    black_spread: float = MaterialLosses.black_spread
    transparent_dropout: float = MaterialLosses.transparent_dropout
    specular_angle_deg: float = MaterialLosses.specular_angle_deg
    specular_dropout: float = MaterialLosses.specular_dropout

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("edge_dropout", "random_dropout", "transparent_dropout", "specular_dropout"):
            check_fraction(f"sensor.{name}", getattr(self, name), low_open=False)
        for name in ("disparity_noise_px", "baseline_m", "stereo_focal_px", "edge_threshold_m"):
            check_nonnegative(f"sensor.{name}", getattr(self, name), finite=False)
        check_positive("sensor.black_half_range_m", self.black_half_range_m)
        check_positive("sensor.black_spread", self.black_spread)
        check_in_range("sensor.specular_angle_deg", self.specular_angle_deg, 0.0, 90.0, "deg")

    @property
    def losses(self) -> MaterialLosses:
        """The challenging surfaces' losses with this sensor's parameters."""
        return MaterialLosses(self.black_half_range_m, self.black_spread, self.transparent_dropout,
                              self.specular_angle_deg, self.specular_dropout)

    def reseed(self, seed: int) -> None:
        super().reseed(seed)
        self._material_rng = np.random.default_rng([seed, 1])

    def depth_sigma_m(self, depth_m: np.ndarray) -> np.ndarray:
        """Standard deviation of the depth noise: sigma_z = z^2 sigma_d / (f b)."""
        return depth_m**2 * (self.disparity_noise_px / (self.stereo_focal_px * self.baseline_m))

    def apply(self, depth_m: np.ndarray, surfaces: PixelSurfaces | None = None) -> np.ndarray:
        depth = np.array(depth_m, dtype=np.float32)
        valid = np.isfinite(depth) & (depth > 0)
        filled = np.where(valid, depth, 0.0).astype(np.float32)
        kernel = np.ones((3, 3), np.uint8)
        span = cv2.dilate(filled, kernel) - cv2.erode(filled, kernel)  # 3 x 3 max - min
        edge = span > self.edge_threshold_m
        u = self._rng.random(depth.shape, dtype=np.float32)
        drop = np.where(edge, u < self.edge_dropout, u < self.random_dropout)
        noisy = depth + self._rng.standard_normal(depth.shape, dtype=np.float32) * self.depth_sigma_m(depth)
        noisy[drop | ~valid] = np.nan
        if surfaces is not None and surfaces.challenging:
            self.losses.apply(noisy, depth, surfaces, self._material_rng, self.depth_sigma_m)
        return self._clip_range(noisy)
