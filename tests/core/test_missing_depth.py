"""The map of where the depth came back invalid, and the objects it finds there (no simulator)."""

from __future__ import annotations

import numpy as np
import pytest

from mvp_tasks.datatypes import GridSpec
from mvp_tasks.experiment.observation import floor_rays
from mvp_tasks.interfaces import GraspMaps
from mvp_tasks.mapping.missing_depth import MissingDepthMap
from mvp_tasks.sensors.camera import WristFrame

SPEC = GridSpec()  # 0.34 m, 5 mm cells, centred on the bin


def _floor(pitch_m: float = 0.001) -> np.ndarray:
    """Rays meeting the floor every ``pitch_m`` over the whole map: (N, 2)."""
    half = SPEC.size_m / 2
    g = np.arange(-half + pitch_m / 2, half, pitch_m)
    return np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)


def _map_with(*lost, **kwargs) -> MissingDepthMap:
    """A map of one view over the whole floor where every other ray inside each of ``lost`` (a
    function of (N, 2) xy -> bool) came back invalid, as over a transparent object."""
    xy = _floor()
    invalid = np.zeros(len(xy), bool)
    for inside in lost:
        invalid |= inside(xy) & (np.arange(len(xy)) % 2 == 0)
    depth_map = MissingDepthMap(SPEC, **kwargs)
    depth_map.add_view(xy, invalid)
    return depth_map


def _disc(centre, radius_m):
    return lambda xy: np.linalg.norm(xy - np.asarray(centre), axis=1) <= radius_m


def _rectangle(centre, length_m, width_m, angle_rad):
    """Long side along ``angle_rad``."""
    u = np.array([np.cos(angle_rad), np.sin(angle_rad)])
    v = np.array([-u[1], u[0]])
    return lambda xy: (np.abs((xy - centre) @ u) <= length_m / 2) & (np.abs((xy - centre) @ v) <= width_m / 2)


def test_rays_count_in_the_cell_where_they_meet_the_floor_and_the_rest_are_dropped():
    depth_map = MissingDepthMap(SPEC)
    xy = np.array([[0.0012, 0.0012], [0.0013, 0.004], [0.0012, 0.0012], [0.5, 0.0], [np.nan, np.nan]])
    depth_map.add_view(xy, np.array([True, False, False, True, True]))
    i, j = SPEC.cell_of(np.array([0.0012, 0.0012]))
    assert depth_map.rays.sum() == 3 and depth_map.rays[i, j] == 3 and depth_map.missing[i, j] == 1
    assert depth_map.share()[i, j] == 0.0  # fewer than min_rays
    depth_map.min_rays = 3
    assert depth_map.share()[i, j] == pytest.approx(1 / 3)
    depth_map.reset()
    assert depth_map.rays.sum() == 0 and depth_map.missing.sum() == 0


def test_one_flag_per_ray_is_required():
    with pytest.raises(ValueError, match="one flag per ray"):
        MissingDepthMap(SPEC).add_view(np.zeros((3, 2)), np.zeros(2, bool))


@pytest.mark.parametrize(("field", "value"), [("min_share", 0.0), ("min_share", 1.5), ("min_rays", 0),
                                              ("min_cells", 0), ("wall_margin_m", -0.01)])
def test_bad_settings_name_the_field(field, value):
    with pytest.raises(ValueError, match=f"missing_depth.{field}"):
        MissingDepthMap(SPEC, **{field: value})


def test_a_disc_of_missing_depth_is_one_object_at_its_centre_with_its_radius():
    (blob,) = _map_with(_disc((0.04, -0.03), 0.03)).blobs()
    assert np.abs(blob.center_xy - [0.04, -0.03]).max() <= SPEC.cell_size_m / 2 + 1e-9
    assert blob.radius_m == pytest.approx(0.03, abs=SPEC.cell_size_m)
    assert blob.missing_share == pytest.approx(0.5, abs=0.02)
    assert blob.extent_m(0.3) == pytest.approx(0.06, abs=SPEC.cell_size_m)
    assert blob.extent_m(0.3, half_width_m=0.0) >= blob.extent_m(0.3)  # the chord through the centre


def test_a_box_is_grasped_across_its_narrow_side():
    (blob,) = _map_with(_rectangle(np.array([-0.02, 0.05]), 0.09, 0.04, np.radians(30))).blobs()
    assert np.degrees(blob.angle_rad) == pytest.approx(120, abs=3)  # the narrow side is across the long one
    assert blob.radius_m == pytest.approx(0.02, abs=SPEC.cell_size_m)
    assert blob.extent_m(blob.angle_rad) == pytest.approx(0.04, abs=SPEC.cell_size_m)
    assert blob.extent_m(blob.angle_rad + np.pi / 2) == pytest.approx(0.09, abs=SPEC.cell_size_m)
    # fingers 2 cm wide closing 30 deg off the narrow side meet the box over 4 / cos 30 + 2 tan 30 cm
    assert blob.extent_m(blob.angle_rad + np.radians(30)) == pytest.approx(0.0577, abs=SPEC.cell_size_m)


def test_two_touching_objects_are_two():
    blobs = _map_with(_disc((-0.03, 0.0), 0.03), _disc((0.03, 0.0), 0.028)).blobs()
    assert len(blobs) == 2
    assert np.abs(blobs[0].center_xy - [-0.03, 0.0]).max() <= SPEC.cell_size_m  # the wider first
    assert np.abs(blobs[1].center_xy - [0.03, 0.0]).max() <= SPEC.cell_size_m


def test_depth_edges_small_losses_and_the_walls_are_no_object():
    edge = _rectangle(np.array([0.0, 0.0]), 0.2, 0.008, 0.0)  # a line under two cells wide
    speck = _disc((0.08, 0.08), 0.008)  # under min_cells
    wall = _rectangle(np.array([0.0, -0.15]), 0.3, 0.03, 0.0)  # along a wall's inner face
    faint = _disc((-0.08, 0.08), 0.03)
    depth_map = _map_with(edge, speck, wall, **{"min_share": 0.25})
    assert depth_map.blobs() == []
    sparse = _map_with(faint, min_share=0.6)  # half the rays lost: under the share asked
    assert sparse.blobs() == []
    assert len(_map_with(faint).blobs()) == 1


def test_rays_are_traced_to_the_floor_from_the_camera():
    K = np.array([[400.0, 0.0, 2.0], [0.0, 400.0, 1.5], [0.0, 0.0, 1.0]])
    cam_to_world = np.eye(4)
    cam_to_world[:3, :3] = np.diag([1.0, -1.0, -1.0])  # looking straight down, image x along world x
    cam_to_world[:3, 3] = [0.05, -0.02, 0.4]
    depth = np.full((4, 5), 0.35, np.float32)
    depth[0, 0] = np.nan
    frame = WristFrame(depth_m=depth, K=K, cam_to_world=cam_to_world, sim_time_s=0.0)
    maps = GraspMaps(quality=np.zeros((4, 5), np.float32), angle_rad=np.zeros((4, 5), np.float32),
                     width_px=np.zeros((4, 5), np.float32))
    xy, invalid = floor_rays(frame, maps)
    assert invalid.tolist() == [True] + [False] * 19
    rows, cols = np.indices((4, 5))
    expected = np.c_[0.05 + (cols.ravel() - 2.0) / 400 * 0.4, -0.02 - (rows.ravel() - 1.5) / 400 * 0.4]
    np.testing.assert_allclose(xy, expected, atol=1e-6)
