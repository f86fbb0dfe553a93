"""How the training views' camera heights are drawn (mvp_tasks.perception.train.rendering): no simulator."""

from __future__ import annotations

import numpy as np
import pytest

from mvp_tasks.perception.train.rendering import ViewSampling, sample_height, sample_viewpoint


def _views(density: str) -> ViewSampling:
    return ViewSampling(views_per_pile=20, seed=0, min_height_m=0.2, max_height_m=0.5, xy_margin_m=0.02,
                        max_yaw_deg=60.0, occlusion_tolerance_m=0.01, crop_size=300, height_density=density)


def test_uniform_heights_are_the_generators_own_draw():
    rng, reference = np.random.default_rng(3), np.random.default_rng(3)
    heights = [sample_height(rng, _views("uniform")) for _ in range(5)]
    assert heights == [reference.uniform(0.2, 0.5) for _ in range(5)]


def test_inverse_square_heights_put_a_band_its_share_of_1_over_h_squared():
    rng = np.random.default_rng(0)
    h = np.array([sample_height(rng, _views("inverse_square")) for _ in range(40_000)])
    assert h.min() >= 0.2 and h.max() <= 0.5
    # P(a <= h < b) = (1/a - 1/b) / (1/0.2 - 1/0.5): 1/3 in 0.20-0.25, 2/27 in 0.45-0.50
    for a, b in [(0.20, 0.25), (0.25, 0.30), (0.45, 0.50)]:
        expected = (1 / a - 1 / b) / 3.0
        assert np.mean((h >= a) & (h < b)) == pytest.approx(expected, abs=0.01)


def test_either_density_takes_one_draw_so_the_rest_of_the_view_is_unchanged():
    for density in ("uniform", "inverse_square"):
        rng, reference = np.random.default_rng(7), np.random.default_rng(7)
        xyz, yaw = sample_viewpoint(rng, _views(density), bin_inner_m=0.3)
        reference.uniform(size=3)
        assert yaw == pytest.approx(np.deg2rad(reference.uniform(-60.0, 60.0)), abs=0)
        assert 0.2 <= xyz[2] <= 0.5


def test_an_unknown_density_or_an_empty_height_range_is_refused_when_the_sampling_is_made():
    with pytest.raises(ValueError, match="ViewSampling.height_density='log'"):
        _views("log")
    with pytest.raises(ValueError, match="min_height_m <= max_height_m, got 0.5, 0.2"):
        ViewSampling(views_per_pile=20, seed=0, min_height_m=0.5, max_height_m=0.2, xy_margin_m=0.02,
                     max_yaw_deg=60.0, occlusion_tolerance_m=0.01, crop_size=300)
