"""The D435's losses on black, transparent and specular surfaces, on synthetic frames."""

from __future__ import annotations

import numpy as np
import pytest

from mvp_tasks.sensors.camera import intrinsics_from_fov
from mvp_tasks.sensors.depth import D435Depth, IdealDepth
from mvp_tasks.sensors.materials import (
    BLACK,
    MATTE,
    SPECULAR,
    TRANSPARENT,
    MaterialLosses,
    PixelSurfaces,
    black_keep_probability,
    floor_depth,
    incidence_cosine,
)

K = intrinsics_from_fov(120, 100, np.deg2rad(40.0))
DOWN = np.diag([1.0, -1.0, -1.0, 1.0])  # optical axis along world -z


def _looking_down(height_m: float) -> np.ndarray:
    pose = DOWN.copy()
    pose[2, 3] = height_m
    return pose


def _plane_depth(normal_cam: np.ndarray, distance_m: float) -> np.ndarray:
    """The z-depth of the plane n . P = d seen by camera K (120 x 100)."""
    rows, cols = np.indices((100, 120), dtype=np.float64)
    rays = np.stack([(cols - K[0, 2]) / K[0, 0], (rows - K[1, 2]) / K[1, 1], np.ones(rows.shape)], -1)
    return (distance_m / (rays @ normal_cam)).astype(np.float32)


@pytest.mark.parametrize("tilt_deg", [0.0, 30.0, 60.0])
def test_the_incidence_cosine_of_a_plane_is_exact(tilt_deg):
    t = np.radians(tilt_deg)
    normal = np.array([np.sin(t), 0.0, np.cos(t)])
    depth = _plane_depth(normal, 0.3)
    cos = incidence_cosine(depth, K)
    rows, cols = np.indices(depth.shape, dtype=np.float64)
    rays = np.stack([(cols - K[0, 2]) / K[0, 0], (rows - K[1, 2]) / K[1, 1], np.ones(rows.shape)], -1)
    expected = np.abs(rays @ normal) / np.linalg.norm(rays, axis=-1)
    # central differences of a plane's depth (not linear in the pixel) are exact to 1e-3 at a 60 deg slant
    np.testing.assert_allclose(cos[1:-1, 1:-1], expected[1:-1, 1:-1], atol=1e-3)
    assert np.isnan(cos[0]).all() and np.isnan(cos[:, -1]).all()
    window = incidence_cosine(depth[10:40, 20:70], K, 10, 20)  # a window knows where it lies
    np.testing.assert_allclose(window[1:-1, 1:-1], cos[11:39, 21:69], atol=1e-6)


def test_a_black_surface_keeps_half_its_pixels_head_on_at_its_half_range_and_more_from_closer():
    keep = black_keep_probability(np.array([0.35, 0.25, 0.5, 0.35]), np.array([1.0, 1.0, 1.0, 0.5]), 0.35, 0.25)
    assert keep[0] == pytest.approx(0.5)
    assert keep[1] > 0.9 and keep[2] < 0.15 and keep[3] < 0.15  # nearer; farther; slanted 60 deg
    assert black_keep_probability(np.array([0.35]), np.array([np.nan]), 0.35, 0.25)[0] == pytest.approx(0.5)


def test_the_floor_behind_a_pixel_is_where_its_ray_meets_the_plane():
    rows, cols = np.array([50.0, 0.0]), np.array([60.0, 0.0])
    depth = floor_depth(K, _looking_down(0.4), rows, cols)
    assert depth[0] == pytest.approx(0.4)
    assert depth[1] == pytest.approx(0.4)  # looking straight down, every ray's z-depth is the height
    tilted = _looking_down(0.4)
    tilted[:3, :3] = tilted[:3, :3] @ np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]])  # looking along the horizon
    assert np.isnan(floor_depth(K, tilted, rows[:1], cols[:1] * 0 + 60.0)[0])


def _surfaces(material_code: int, box=(slice(30, 70), slice(40, 80))) -> PixelSurfaces:
    material = np.zeros((100, 120), np.uint8)
    material[box] = material_code
    return PixelSurfaces(material, K, _looking_down(0.45))


def test_matte_frames_are_untouched_and_draw_nothing():
    depth = np.full((100, 120), 0.3, np.float32)
    rng = np.random.default_rng(0)
    out = MaterialLosses().apply(depth.copy(), depth, _surfaces(MATTE), rng, lambda z: 0.0 * z)
    np.testing.assert_array_equal(out, depth)
    assert rng.random() == np.random.default_rng(0).random()  # no number was drawn


def test_black_loses_more_from_farther():
    losses = MaterialLosses()
    shares = []
    for z in (0.25, 0.35, 0.5):
        depth = np.full((100, 120), z, np.float32)
        out = losses.apply(depth.copy(), depth, _surfaces(BLACK), np.random.default_rng(1), lambda d: 0.0 * d)
        shares.append(np.isfinite(out[30:70, 40:80]).mean())
        assert np.isfinite(out[:30]).all()  # the matte rest is untouched
    assert shares[0] > 0.8 and 0.3 < shares[1] < 0.7 and shares[2] < 0.15


def test_transparent_pixels_read_the_floor_behind_or_nothing():
    depth = np.full((100, 120), 0.3, np.float32)  # a transparent object 0.3 m away, the floor 0.45 m
    out = MaterialLosses(transparent_dropout=0.5).apply(depth.copy(), depth, _surfaces(TRANSPARENT),
                                                        np.random.default_rng(2), lambda d: 0.0 * d)
    region = out[30:70, 40:80]
    seen = region[np.isfinite(region)]
    assert 0.4 < np.isnan(region).mean() < 0.6
    np.testing.assert_allclose(seen, 0.45, atol=1e-5)


def test_specular_surfaces_lose_the_pixels_that_face_the_camera():
    t = np.radians(30.0)
    depth = _plane_depth(np.array([np.sin(t), 0.0, np.cos(t)]), 0.3)  # tilted 30 deg: no pixel faces the camera
    flat = np.full((100, 120), 0.3, np.float32)
    losses = MaterialLosses(specular_angle_deg=12.0, specular_dropout=1.0)
    assert np.isfinite(losses.apply(depth.copy(), depth, _surfaces(SPECULAR), np.random.default_rng(3),
                                    lambda d: 0.0 * d)).all()
    out = losses.apply(flat.copy(), flat, _surfaces(SPECULAR), np.random.default_rng(3), lambda d: 0.0 * d)
    assert np.isnan(out[31:69, 41:79]).all() and np.isfinite(out[:30]).all()


def test_the_d435_applies_the_losses_from_a_stream_of_its_own_and_the_ideal_sensor_none():
    depth = np.full((100, 120), 0.45, np.float32)
    d435 = D435Depth(width=120, height=100, fov_y_deg=40.0)
    d435.reseed(5)
    plain = d435.apply(depth)
    d435.reseed(5)
    black = d435.apply(depth, _surfaces(BLACK))
    outside = np.ones(depth.shape, bool)
    outside[30:70, 40:80] = False
    np.testing.assert_array_equal(black[outside], plain[outside])  # the base noise is the same
    assert np.isnan(black[30:70, 40:80]).mean() > 0.8
    np.testing.assert_array_equal(IdealDepth(width=120, height=100, fov_y_deg=40.0).apply(depth, _surfaces(BLACK)),
                                  depth)


def test_bad_loss_parameters_name_the_field():
    with pytest.raises(ValueError, match="sensor.black_half_range_m"):
        D435Depth(black_half_range_m=0.0)
    with pytest.raises(ValueError, match="sensor.transparent_dropout"):
        D435Depth(transparent_dropout=1.5)
    with pytest.raises(ValueError, match="sensor.specular_angle_deg"):
        D435Depth(specular_angle_deg=120.0)
