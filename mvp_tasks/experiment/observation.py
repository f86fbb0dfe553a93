"""From a depth frame's grasp maps to world-frame grid-map observations.

GG-CNN predicts a grasp at every pixel (Morrison et al. 2019, Sec. IV-A); each pixel is
deprojected with K and the camera pose, its image-plane finger axis is rotated into the
world and measured about world z, and its width converted to metres.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from mvp_tasks.interfaces import CroppedGraspMaps, GraspMaps
from mvp_tasks.perception.ggcnn import width_px_to_m
from mvp_tasks.perception.preprocessing import wrap_angle_half_turn
from mvp_tasks.sensors.camera import WristFrame


@dataclass(frozen=True)
class WorldObservation:
    """Flat (N,) arrays ready for ``GridMap.add_observation``; NaN points are invalid pixels."""

    points_xyz: np.ndarray
    quality: np.ndarray
    angle_rad: np.ndarray
    width_m: np.ndarray


def finger_axis_world(angle_rad: np.ndarray, cam_to_world: np.ndarray) -> np.ndarray:
    """Angle about world z, in [0, pi), of image-plane finger axes (GG-CNN convention:
    from +col towards -row, i.e. (cos a, -sin a, 0) in the OpenCV camera frame)."""
    a = np.asarray(angle_rad, dtype=np.float32)
    c, s = np.cos(a), np.sin(a)
    R = cam_to_world[:3, :3].astype(np.float32)
    return wrap_angle_half_turn(np.arctan2(R[1, 0] * c - R[1, 1] * s, R[0, 0] * c - R[0, 1] * s))


@lru_cache(maxsize=8)
def _rays(K_bytes: bytes, shape: tuple[int, int], crop) -> np.ndarray:
    """(H * W, 3) float32 camera-frame rays (x/z, y/z, 1) of the prediction grid's pixels."""
    K = np.frombuffer(K_bytes, dtype=np.float64).reshape(3, 3)
    if crop is not None:
        rows, cols = crop.image_grid()
    else:
        rows, cols = np.indices(shape, dtype=np.float64)
    rays = np.stack([(cols - K[0, 2]) / K[0, 0], (rows - K[1, 2]) / K[1, 1], np.ones(rows.shape)], -1)
    return np.ascontiguousarray(rays.reshape(-1, 3), dtype=np.float32)


def floor_rays(frame: WristFrame, maps: GraspMaps) -> tuple[np.ndarray, np.ndarray]:
    """Where every prediction pixel's ray meets the floor plane z = 0, (N, 2) world xy (NaN for a ray
    that does not go down), and whether the pixel's depth was invalid, (N,) bool: what
    ``mapping.missing_depth.MissingDepthMap.add_view`` takes."""
    K = np.ascontiguousarray(frame.K, dtype=np.float64)
    crop = maps.crop if isinstance(maps, CroppedGraspMaps) else None
    invalid = ~maps.valid if crop is not None else ~np.isfinite(frame.depth_m)
    rays = _rays(K.tobytes(), maps.quality.shape, crop).astype(np.float64)
    R, t = frame.cam_to_world[:3, :3], frame.cam_to_world[:3, 3]
    down = rays @ R.T
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(down[:, 2] < 0, -t[2] / down[:, 2], np.nan)
    floor_xy = np.empty((len(down), 2))
    for k in range(2):  # column by column: broadcasting over an (N, 2) view is the slow path
        floor_xy[:, k] = t[k] + down[:, k] * s
    return floor_xy, np.asarray(invalid).reshape(-1)


def to_world(frame: WristFrame, maps: GraspMaps) -> WorldObservation:
    """World observations of every prediction pixel.

    ``CroppedGraspMaps`` (GG-CNN's, the oracle's) live on the network's crop grid and carry the
    depth they saw; plain ``GraspMaps`` must be the size of the frame and use its depth. Widths in image pixels convert with the pinhole model along the finger axis.
    """
    K = np.ascontiguousarray(frame.K, dtype=np.float64)
    crop = maps.crop if isinstance(maps, CroppedGraspMaps) else None
    if crop is not None:
        depth = np.where(maps.valid, maps.depth_m, np.nan)
    else:
        if maps.quality.shape != frame.depth_m.shape:
            raise ValueError(f"GraspMaps without a crop must match the frame's shape {frame.depth_m.shape}, "
                             f"got {maps.quality.shape}")
        depth = frame.depth_m
    depth = np.asarray(depth, np.float32).reshape(-1)
    rays = _rays(K.tobytes(), maps.quality.shape, crop)
    R = frame.cam_to_world[:3, :3].astype(np.float32)
    t = frame.cam_to_world[:3, 3].astype(np.float32)
    # per component: numpy's BLAS path for an (N, 3) @ (3, 3) product is the slow one here
    rx, ry = rays[:, 0], rays[:, 1]
    points = np.empty((len(depth), 3), np.float32)
    for i in range(3):
        points[:, i] = (R[i, 0] * rx + R[i, 1] * ry + R[i, 2]) * depth + t[i]
    a = maps.angle_rad.reshape(-1).astype(np.float32)
    width_m = width_px_to_m(maps.width_px.reshape(-1).astype(np.float32, copy=False), depth, K,
                            angle_rad=a)
    return WorldObservation(points_xyz=points, quality=maps.quality.reshape(-1),
                            angle_rad=finger_axis_world(a, frame.cam_to_world), width_m=width_m)
