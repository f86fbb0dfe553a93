"""World grasp labels projected into a depth image, GG-CNN's conventions (see :mod:`.labels`),
and which of them the image sees."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mvp_tasks.perception.train.labels import WorldGrasps
from mvp_tasks.sensors.camera import project


@dataclass(frozen=True)
class ImageGrasps:
    """World grasps seen in one image crop.

    ``rows`` (M, 5) [center_row, center_col, angle_rad, width_px, length_px] in crop pixels
    (GG-CNN conventions, see the module docstring); ``index`` (M,) into the world grasps;
    ``pixel`` (M, 2) the centre (row, col) in the full image; ``depth_m`` (M,) the expected
    z-depth of the object's top at the centre.
    """

    rows: np.ndarray
    index: np.ndarray
    pixel: np.ndarray
    depth_m: np.ndarray

    def take(self, mask: np.ndarray) -> ImageGrasps:
        return ImageGrasps(self.rows[mask], self.index[mask], self.pixel[mask], self.depth_m[mask])


def project_grasps(grasps: WorldGrasps, K: np.ndarray, cam_to_world: np.ndarray, crop_row0: int,
                   crop_col0: int, crop_size: int) -> ImageGrasps:
    """Project grasps into a camera (OpenCV optical frame) and keep those centred in the crop.

    The centre is the object's top above the contacts' midpoint; the angle and width come from
    the two points half a width either side of it along the finger axis, the length from the
    points half a jaw length either side across it.
    """
    s = grasps.surface_point_m
    u = np.c_[np.cos(grasps.angle_rad), np.sin(grasps.angle_rad), np.zeros(len(grasps))]
    v = np.c_[-u[:, 1], u[:, 0], np.zeros(len(grasps))]
    hw, hl = grasps.width_m[:, None] / 2, grasps.jaw_length_m[:, None] / 2
    pts = np.stack([s, s - hw * u, s + hw * u, s - hl * v, s + hl * v], axis=1)
    rc, z = project(pts, K, cam_to_world, return_depth=True)
    d = rc[:, 2] - rc[:, 1]
    angle = np.mod(np.arctan2(-d[:, 0], d[:, 1]), np.pi)
    width = np.linalg.norm(d, axis=1)
    length = np.linalg.norm(rc[:, 4] - rc[:, 3], axis=1)
    r, c = rc[:, 0, 0] - crop_row0, rc[:, 0, 1] - crop_col0
    inside = (np.all(z > 0, axis=1) & (np.round(r) >= 0) & (np.round(r) < crop_size)
              & (np.round(c) >= 0) & (np.round(c) < crop_size) & (width > 0) & (length > 0))
    rows = np.c_[r, c, angle, width, length][inside]
    return ImageGrasps(rows, np.flatnonzero(inside), rc[inside, 0], z[inside, 0])


def visible(image_grasps: ImageGrasps, depth_m: np.ndarray, tolerance_m: float = 0.01,
            window_px: int = 2) -> np.ndarray:
    """(M,) whether each grasp centre is seen: the median valid depth in a (2w+1)^2 window at
    the centre pixel is within ``tolerance_m`` of the object's top there (False if no depth)."""
    h, w = depth_m.shape
    r = np.round(image_grasps.pixel[:, 0]).astype(np.int64)
    c = np.round(image_grasps.pixel[:, 1]).astype(np.int64)
    off = np.arange(-window_px, window_px + 1)
    rr = np.clip(r[:, None, None] + off[None, :, None], 0, h - 1)
    cc = np.clip(c[:, None, None] + off[None, None, :], 0, w - 1)
    patch = depth_m[rr, cc].reshape(len(r), (2 * window_px + 1) ** 2)
    ok = np.isfinite(patch).any(axis=1)
    measured = np.full(len(r), np.nan)
    if ok.any():
        measured[ok] = np.nanmedian(patch[ok], axis=1)
    return ok & (np.abs(measured - image_grasps.depth_m) <= tolerance_m)
