import numpy as np

from mvp_tasks.interfaces import GraspMaps


class NearestSurface:
    """Grasps what is nearest the camera: quality 1 at the nearest pixel, falling to 0 at
    ``depth_range_m`` behind it; the fingers close along the image rows at a fixed opening."""

    def __init__(self, depth_range_m: float = 0.1, width_px: float = 60.0):
        self.depth_range_m, self.width_px = depth_range_m, width_px

    def predict(self, depth_m: np.ndarray, K: np.ndarray) -> GraspMaps:
        depth = np.where(np.isfinite(depth_m), depth_m, np.inf).astype(np.float32)
        quality = np.clip(1 - (depth - depth.min()) / self.depth_range_m, 0, 1)
        return GraspMaps(quality, np.zeros_like(quality), np.full_like(quality, self.width_px))
