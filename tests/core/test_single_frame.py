"""The paper's single-viewpoint baseline grasps the detector's own best pixel (map=single_frame)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mvp_tasks.experiment.observation import to_world
from mvp_tasks.interfaces import GraspMaps
from mvp_tasks.mapping.grid_map import GridSpec
from mvp_tasks.mapping.single_frame import SingleFrameGrasps
from mvp_tasks.sensors.camera import WristFrame

H = W = 40
K = np.array([[50.0, 0.0, 19.5], [0.0, 50.0, 19.5], [0.0, 0.0, 1.0]])


def _looking_down(xyz) -> np.ndarray:
    """cam_to_world of a camera at ``xyz`` looking straight down (OpenCV: x right = world +x,
    y down = world -y, z forward = world -z)."""
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = xyz
    return T


def _frame_and_maps(best=(12, 27), second=(30, 5)):
    depth = np.full((H, W), 0.5, np.float32)
    depth[best] = 0.45  # the best pixel lies on an object 5 cm high
    quality = np.full((H, W), 0.2, np.float32)
    quality[best], quality[second] = 0.9, 0.8
    angle = np.zeros((H, W), np.float32)
    angle[best] = 0.3
    width = np.full((H, W), 5.0, np.float32)
    frame = WristFrame(depth_m=depth, K=K, cam_to_world=_looking_down([0.01, -0.02, 0.5]), sim_time_s=0.0)
    return frame, GraspMaps(quality=quality, angle_rad=angle, width_px=width)


def test_single_view_picks_the_detectors_argmax_pixel_deprojected():
    frame, maps = _frame_and_maps()
    grasps = SingleFrameGrasps(GridSpec(size_m=0.34, cell_size_m=0.005))
    obs = to_world(frame, maps)
    grasps.add_observation(obs.points_xyz, obs.quality, obs.angle_rad, obs.width_m)
    best = grasps.best_grasp()
    row, col = 12, 27
    z = 0.45
    expected = [0.01 + (col - 19.5) / 50 * z, -0.02 - (row - 19.5) / 50 * z, 0.5 - z]
    np.testing.assert_allclose(best.center_xyz, expected, atol=1e-6)
    assert best.quality == pytest.approx(0.9)
    # the image's axis at 0.3 rad from +col towards -row is, seen from above, +x towards +y
    assert best.angle_rad == pytest.approx(0.3, abs=1e-6)
    assert best.width_m == pytest.approx(5.0 / 50 * z, rel=1e-5)
    assert math.isnan(best.entropy)
    ranked = [g.quality for g in grasps.grasp_candidates(3)]
    assert ranked == pytest.approx([0.9, 0.8, 0.2])


def test_single_frame_keeps_the_latest_frame_only_and_no_failure_map():
    frame, maps = _frame_and_maps()
    grasps = SingleFrameGrasps(GridSpec(size_m=0.34, cell_size_m=0.005))
    assert grasps.best_grasp() is None
    obs = to_world(frame, maps)
    grasps.add_observation(obs.points_xyz, obs.quality, obs.angle_rad, obs.width_m)
    first, seen = grasps.best_grasp(), int(grasps.observation_count.sum())
    grasps.add_failure(first.center_xyz[:2])
    assert grasps.best_grasp().center_xyz == pytest.approx(first.center_xyz)
    _, moved = _frame_and_maps(best=(3, 3), second=(4, 4))
    obs2 = to_world(frame, moved)
    grasps.add_observation(obs2.points_xyz, obs2.quality, obs2.angle_rad, obs2.width_m)
    assert grasps.observation_count.sum() == seen  # one frame's pixels, not two frames'
    # the new maps' best pixel, (3, 3), over the floor
    np.testing.assert_allclose(grasps.best_grasp().center_xyz, [0.01 - 16.5 / 50 * 0.5, -0.02 + 16.5 / 50 * 0.5, 0.0],
                               atol=1e-6)
    assert np.nanmax(grasps.mean_height()) == pytest.approx(0.05)
    grasps.reset()
    assert grasps.best_grasp() is None and grasps.observation_count.sum() == 0


def test_single_frame_leaves_out_the_edge_rings_and_invalid_pixels():
    grasps = SingleFrameGrasps(GridSpec(size_m=0.05, cell_size_m=0.005), edge_cells=1)  # 10 x 10
    pts = np.array([[-0.024, 0.0, 0.0], [0.0, 0.0, np.nan], [0.01, 0.01, 0.02], [0.5, 0.0, 0.0]])
    grasps.add_observation(pts, np.array([0.99, 0.98, 0.5, 0.97]), np.zeros(4), np.full(4, 0.02))
    assert [g.center_xyz[0] for g in grasps.grasp_candidates(10)] == pytest.approx([0.01])
    with pytest.raises(ValueError, match="limit must be an integer >= 1, got 0"):
        grasps.grasp_candidates(0)


def test_both_grasp_maps_keep_the_pick_loops_contract():
    from mvp_tasks.interfaces import GraspMap
    from mvp_tasks.mapping.grid_map import GridMap

    assert isinstance(SingleFrameGrasps(GridSpec()), GraspMap) and isinstance(GridMap(GridSpec()), GraspMap)
