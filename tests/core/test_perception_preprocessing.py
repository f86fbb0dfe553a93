"""GG-CNN pre-/post-processing: crop, inpainting, scaling, filters, angle wrapping."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from mvp_tasks.perception.preprocessing import (
    CropTransform,
    centre_crop,
    gaussian_blur,
    inpaint_depth,
    invalid_mask,
    normalise_depth,
    postprocess,
    preprocess_depth,
    wrap_angle_half_turn,
)


def test_centre_crop_offsets_and_too_small_image():
    crop = centre_crop((480, 640), 300, 300)
    assert (crop.row0, crop.col0, crop.scale) == (90, 170, 1.0)
    with pytest.raises(ValueError, match="crop_size=500"):
        centre_crop((480, 640), 500, 300)


def test_crop_transform_round_trip_and_pixel_centres():
    crop = CropTransform(row0=10, col0=20, crop_size=200, out_size=100)
    rows, cols = crop.to_image([0, 99], [0, 99])
    # Output pixel 0 covers image pixels 10 and 11 of the crop: centre 10.5.
    np.testing.assert_allclose(rows, [10.5, 10 + 199 - 0.5])
    np.testing.assert_allclose(cols, [20.5, 20 + 199 - 0.5])
    back = crop.to_output(rows, cols)
    np.testing.assert_allclose(back, ([0, 99], [0, 99]))
    grid_r, grid_c = crop.image_grid()
    assert grid_r.shape == (100, 100) and grid_r[5, 0] == rows[0] + 5 * 2 and grid_c[0, 7] == 20.5 + 14


def test_invalid_mask_nan_zero_negative_inf():
    d = np.array([[0.5, np.nan, 0.0], [-1.0, np.inf, 0.4]], np.float32)
    np.testing.assert_array_equal(invalid_mask(d), [[False, True, True], [True, True, False]])


def test_inpaint_fills_holes_from_neighbours_and_keeps_valid_pixels():
    rng = np.random.default_rng(0)
    yy, xx = np.mgrid[0:64, 0:64]
    depth = (0.5 + 0.001 * xx).astype(np.float32)  # a gentle slope
    holes = rng.random(depth.shape) < 0.1
    holes[30:34, 30:34] = True
    holes[0, :5] = True  # at the border too
    broken = depth.copy()
    broken[holes] = np.nan
    broken[5, 5] = 0.0
    filled = inpaint_depth(broken)
    assert filled.dtype == np.float32 and np.all(np.isfinite(filled))
    valid = ~invalid_mask(broken)
    np.testing.assert_allclose(filled[valid], depth[valid], atol=1e-6)
    np.testing.assert_allclose(filled, depth, atol=3e-3)  # holes take their neighbours' depth
    assert np.all(inpaint_depth(np.full((8, 8), np.nan, np.float32)) == 0)
    np.testing.assert_array_equal(inpaint_depth(depth), depth)


def test_preprocess_resizes_and_marks_invalid_pixels():
    depth = np.full((480, 640), 0.6, np.float32)
    depth[200:220, 300:320] = np.nan
    pre = preprocess_depth(depth, crop_size=400, out_size=200)
    assert pre.depth_m.shape == pre.invalid.shape == (200, 200)
    assert pre.crop == CropTransform(40, 120, 400, 200)
    np.testing.assert_allclose(pre.depth_m, 0.6, atol=1e-5)
    # image rows 200-219, cols 300-319 -> output rows (200-40)/2 = 80..89, cols 90..99
    assert pre.invalid[80:90, 90:100].all() and pre.invalid.sum() == 100


def test_normalise_subtracts_mean_and_clips():
    d = np.array([[0.5, 0.7], [0.3, 3.5]], np.float32)
    out = normalise_depth(d)
    np.testing.assert_allclose(out, np.clip(d - d.mean(), -1, 1), atol=1e-6)
    assert out.max() == 1.0 and out.dtype == np.float32
    assert abs(normalise_depth(d[:1]).mean()) < 1e-7


@pytest.mark.parametrize("sigma", [1.0, 2.0, 5.0])
def test_gaussian_blur_equals_scipy_gaussian_filter(sigma):
    img = np.random.default_rng(1).normal(size=(60, 70)).astype(np.float32)
    np.testing.assert_allclose(gaussian_blur(img, sigma), ndimage.gaussian_filter(img, sigma),
                               atol=1e-5)


def test_wrap_angle_half_turn():
    a = np.array([-np.pi / 2, -1e-9, 0.0, 1.0, np.pi - 1e-7, np.pi / 2], np.float32)
    out = wrap_angle_half_turn(a)
    assert np.all((out >= 0) & (out < np.float32(np.pi)))
    np.testing.assert_allclose(np.cos(2 * out), np.cos(2 * a.astype(np.float64)), atol=1e-6)


def test_postprocess_angle_width_quality():
    h = w = 40
    phi = 2.5  # rad, in (pi/2, pi): checks the wrap of atan2's negative half
    raw = np.stack([np.full((h, w), 0.8), np.full((h, w), np.cos(2 * phi)),
                    np.full((h, w), np.sin(2 * phi)), np.full((h, w), 0.2)]).astype(np.float32)
    invalid = np.zeros((h, w), bool)
    invalid[:, :10] = True
    maps = postprocess(raw, invalid)
    np.testing.assert_allclose(maps.angle_rad, phi, atol=1e-5)
    np.testing.assert_allclose(maps.width_px, 0.2 * 150, atol=1e-4)
    assert maps.quality[:, :2].max() == 0  # radius 8 px and abs(maps.quality[20, 30] - 0.8) < 1e-5
    raw[0] = 3.0  # not clipped above (the ranking of peaks over 1 survives), clipped below
    np.testing.assert_allclose(postprocess(raw).quality, 3.0, rtol=1e-6)
    raw[0] = -0.5
    assert postprocess(raw).quality.max() == 0.0
    with pytest.raises(ValueError, match=r"\(4, H, W\)"):
        postprocess(raw[:3])


def test_postprocess_keeps_the_ranking_of_peaks_over_one():
    """A linear quality head overshoots 1; clipping there would make the two peaks tie and
    the peak search would take the first in raster order (the lower one here)."""
    from mvp_tasks.perception.train.targets import detect_grasps

    rows, cols = np.mgrid[0:100, 0:100]
    bump = lambda r, c, h: h * np.exp(-((rows - r) ** 2 + (cols - c) ** 2) / (2 * 6.0 ** 2))  # noqa: E731
    raw = np.zeros((4, 100, 100), np.float32)
    raw[0] = bump(30, 30, 1.3) + bump(70, 70, 1.6)
    raw[1] = 1.0  # cos 2 phi: angle 0
    raw[3] = 0.1
    maps = postprocess(raw)
    best = detect_grasps(maps.quality, maps.angle_rad, maps.width_px, num_peaks=2)
    assert [(g.center_row, g.center_col) for g in best] == [(70, 70), (30, 30)]
