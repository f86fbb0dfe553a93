"""Perfect perception through the detector's interface: ``perception=oracle``.

``OracleGraspPredictor.predict(depth_m, K)`` ignores what the depth image shows and returns the
grasp maps that the ground-truth grasps of the current pile draw, as GG-CNN's training targets
are drawn (Morrison et al., RSS 2018, Sec. IV-B): each visible ground-truth grasp fills the centre
third of its rectangle with quality 1, its angle and its width; every other pixel has quality 0.
The grasps come from ``tasks.ground_truth.SceneGroundTruth`` (the antipodal labels of
``perception.train.labels``), projected into the camera at its current pose, and only those whose
centre the depth image sees (occlusion respected, ``perception.train.projection.visible``) are drawn.
Every controller runs with it unchanged; its success rate is the execution ceiling of the world.
"""

from __future__ import annotations

import numpy as np

from mvp_tasks.perception.ggcnn import GraspPrediction
from mvp_tasks.perception.preprocessing import centre_crop, invalid_mask
from mvp_tasks.perception.train.projection import project_grasps, visible
from mvp_tasks.perception.train.targets import GraspRect, rect_mask
from mvp_tasks.validation import check_int, check_positive


class OracleGraspPredictor:
    """Grasp maps drawn from the pile's ground-truth grasps (Hydra schema = this constructor).

    ``ground_truth``: a ``SceneGroundTruth`` attached to the env (passed at run time by the
    experiment app); ``crop_size``: the centre square of the image the maps cover (GG-CNN's
    default 300, so that the field of view matches the detector's); ``occlusion_tolerance_m``:
    a grasp is drawn when the depth at its centre is within this of the object's top there.
    """

    def __init__(self, ground_truth=None, crop_size: int = 300, occlusion_tolerance_m: float = 0.01) -> None:
        self.ground_truth = ground_truth
        self.crop_size = check_int("perception.crop_size", crop_size, 1)
        self.occlusion_tolerance_m = check_positive("perception.occlusion_tolerance_m", occlusion_tolerance_m)

    def predict(self, depth_m: np.ndarray, K: np.ndarray) -> GraspPrediction:
        """The ground truth's grasp maps for the frame the wrist camera has just taken."""
        from mvp_tasks.tasks.wrist_camera import wrist_camera_pose

        if self.ground_truth is None:
            raise RuntimeError("OracleGraspPredictor has no ground truth: build it through the experiment app "
                               "(perception=oracle) or pass ground_truth=SceneGroundTruth(env)")
        depth_m = np.asarray(depth_m, dtype=np.float32)
        crop = centre_crop(depth_m.shape, self.crop_size, self.crop_size)
        cam_to_world = wrist_camera_pose(self.ground_truth.env)
        projected = project_grasps(self.ground_truth.grasps(), np.asarray(K, np.float64), cam_to_world,
                                   crop.row0, crop.col0, crop.crop_size)
        seen = projected.take(visible(projected, depth_m, self.occlusion_tolerance_m))
        return draw_grasp_maps(seen.rows, seen.depth_m, depth_m[crop.row0:crop.row0 + crop.crop_size,
                                                               crop.col0:crop.col0 + crop.crop_size],
                               crop, self.occlusion_tolerance_m)


def draw_grasp_maps(rows: np.ndarray, surface_depth_m: np.ndarray, depth_crop_m: np.ndarray, crop,
                    tolerance_m: float = 0.01) -> GraspPrediction:
    """Maps over a crop from grasp rows (M, 5) [row, col, angle, width_px, length_px] in crop pixels:
    quality 1 over each rectangle's centre third (later grasps overwrite earlier ones), 0 elsewhere.

    Only pixels whose depth lies within ``tolerance_m`` of the grasp's surface depth there
    (``surface_depth_m``, (M,)) are drawn: a pixel of the centre third that sees the floor
    beside a thin object, or through a ring's hole, is not a grasp at its own depth.
    """
    shape = depth_crop_m.shape
    quality = np.zeros(shape, np.float32)
    angle = np.zeros(shape, np.float32)
    width = np.zeros(shape, np.float32)
    surface_depth_m = np.asarray(surface_depth_m, dtype=np.float64).reshape(-1)
    for row, surface in zip(np.asarray(rows, dtype=np.float64).reshape(-1, 5), surface_depth_m):
        rect = GraspRect.from_row(row)
        rr, cc = rect_mask(rect, shape, width_fraction=1.0 / 3.0)
        on_surface = np.abs(depth_crop_m[rr, cc] - surface) <= tolerance_m
        rr, cc = rr[on_surface], cc[on_surface]
        quality[rr, cc] = 1.0
        angle[rr, cc] = rect.angle_rad
        width[rr, cc] = rect.width_px
    valid = ~invalid_mask(depth_crop_m)
    quality[~valid] = 0.0
    return GraspPrediction(quality=quality, angle_rad=angle, width_px=width,
                           depth_m=np.where(valid, depth_crop_m, np.nan).astype(np.float32), valid=valid, crop=crop)
