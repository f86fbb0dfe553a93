"""How the grid map picks its grasp (mvp_tasks.mapping.selection): the ranking, the edge cells,
the candidates, and the authors' failure map."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mvp_tasks.interfaces import Grasp
from mvp_tasks.mapping.grid_map import GridMap, GridSpec


def _observe(grid: GridMap, xy, quality, times=1, z=0.02, angle=0.3, width=0.04):
    pts = np.tile([[xy[0], xy[1], z]], (times, 1))
    grid.add_observation(pts, np.full(times, quality), np.full(times, angle), np.full(times, width))


@pytest.mark.parametrize("selection", ["observed", "prior"])
def test_best_grasp_picks_highest_mean_quality_and_skips_edges(selection):
    grid = GridMap(GridSpec(), edge_cells=4, selection=selection)
    xs, ys = grid.spec.cell_centers_m()
    _observe(grid, (xs[1], ys[30]), 0.99, times=500)   # edge ring: never picked
    _observe(grid, (xs[20], ys[40]), 0.85, times=500, z=0.031, angle=1.0, width=0.05)
    _observe(grid, (xs[40], ys[20]), 0.55, times=500)
    grasp = grid.best_grasp()
    assert isinstance(grasp, Grasp)
    np.testing.assert_allclose(grasp.center_xyz, [xs[20], ys[40], 0.031], atol=1e-12)
    assert grasp.width_m == pytest.approx(0.05)
    # observed: the observations' own mean (quality bin 8 of 10: 0.85); prior: the prior-included mean
    assert grasp.quality == pytest.approx(0.85 if selection == "observed" else grid.mean_quality()[20, 40])
    assert grasp.entropy == pytest.approx(grid.entropy()[20, 40])
    # Angle bin of 1.0 rad with 18 bins: bin 5, centre 55 deg.
    assert grasp.angle_rad == pytest.approx(math.radians(55))


def test_observed_selection_never_picks_a_cell_the_prior_decides():
    """One view puts a few floor pixels (q ~ 0, width 0) in a cell and tens of real-grasp pixels at
    q ~ 0.3 in another: the prior-included mean ranks the floor cell first (about 0.49 against 0.44),
    the observations' own mean ranks the grasp first, and a cell under ``min_observations`` or
    ``min_width_m`` is never picked, however high its quality."""
    xs, ys = GridSpec().cell_centers_m()
    floor, grasp_cell, sparse = (xs[30], ys[30]), (xs[40], ys[40]), (xs[20], ys[20])

    def view(grid, extra=False):
        _observe(grid, floor, 0.02, times=3, z=0.0, width=0.0)
        _observe(grid, grasp_cell, 0.31, times=40, z=0.03, width=0.04)
        if extra:
            _observe(grid, sparse, 0.99, times=4, z=0.03, width=0.04)      # 4 < min_observations
            _observe(grid, (xs[25], ys[45]), 0.99, times=50, width=0.004)  # under min_width_m
        return grid

    prior = view(GridMap(GridSpec(), selection="prior"))
    assert prior.best_grasp().center_xyz[:2] == pytest.approx(floor)  # the prior decides
    grid = view(GridMap(GridSpec(), selection="observed", min_observations=5, min_width_m=0.005), extra=True)
    assert grid.best_grasp().center_xyz[:2] == pytest.approx(grasp_cell)
    assert grid.best_grasp().quality == pytest.approx(0.35)  # bin 3's centre
    picked = {tuple(np.round(g.center_xyz[:2], 6)) for g in grid.grasp_candidates(100)}
    assert picked == {tuple(np.round(grasp_cell, 6))}  # the floor passes neither test; nothing else may be picked
    score = grid.selection_score()
    assert np.isfinite(score).sum() == 1 and np.isinf(score[30, 30]) and np.isinf(score[20, 20])


def test_grasp_candidates_are_ranked_best_first_and_skip_failures():
    grid = GridMap(GridSpec())
    xs, ys = grid.spec.cell_centers_m()
    for k, q in enumerate([0.55, 0.95, 0.75, 0.65]):
        _observe(grid, (xs[10 + 5 * k], ys[34]), q, times=20)
    ranked = [g.quality for g in grid.grasp_candidates(3)]
    assert ranked == pytest.approx([0.95, 0.75, 0.65])
    assert grid.best_grasp().quality == pytest.approx(0.95)
    grid.add_failure((xs[15], ys[34]))  # 0.95 - 0.5; its neighbours 5 cells away lose 0.5 exp(-0.5 (5 / 1.5)^2)
    tail = 0.5 * math.exp(-0.5 * (5 / 1.5) ** 2)
    assert [g.quality for g in grid.grasp_candidates(10)] == pytest.approx([0.75 - tail, 0.65, 0.55 - tail, 0.45])
    with pytest.raises(ValueError, match="limit"):
        grid.grasp_candidates(0)


def test_best_grasp_none_until_an_inner_cell_is_seen():
    grid = GridMap(GridSpec(), edge_cells=4)
    assert grid.best_grasp() is None
    _observe(grid, (0.168, 0.0), 0.9)  # outermost ring
    assert grid.best_grasp() is None


def _authors_failure_update(failures, cell, sigma_cells):
    """The authors' add_failure_point: a one-hot cell blurred by scipy's gaussian_filter (mode
    nearest, truncate 3), then failures = 0.5 * failures + 0.5 * blurred / max(blurred)."""
    from scipy.ndimage import gaussian_filter

    one_hot = np.zeros_like(failures)
    one_hot[cell] = 1.0
    blurred = gaussian_filter(one_hot, sigma_cells, mode="nearest", truncate=3)
    return 0.5 * failures + 0.5 * blurred / blurred.max()


def test_failure_map_is_the_authors_update_rule():
    grid = GridMap(GridSpec(), edge_cells=4)  # failure_sigma_m 7.5 mm, decay 0.5, gain 0.5
    xs, ys = grid.spec.cell_centers_m()
    first, second = (xs[20] + 0.002, ys[40] - 0.001), (xs[23], ys[38])  # anywhere in a cell: its centre
    _observe(grid, (xs[20], ys[40]), 0.85, times=500)
    _observe(grid, (xs[40], ys[20]), 0.75, times=500)
    assert grid.best_grasp().center_xyz[:2] == pytest.approx((xs[20], ys[40]))
    grid.add_failure(first)
    authors = _authors_failure_update(np.zeros((68, 68)), (20, 40), 1.5)
    np.testing.assert_allclose(grid.failure_map, authors, atol=1e-12)
    assert grid.failure_map[20, 40] == pytest.approx(0.5)
    assert grid.best_grasp().center_xyz[:2] == pytest.approx((xs[40], ys[20]))
    assert grid.best_grasp().quality == pytest.approx(0.75)  # reported after the penalty
    assert next(grid.grasp_candidates(2), None).quality == pytest.approx(0.75)
    grid.add_failure(np.array([*second, 0.0]))
    authors = _authors_failure_update(authors, (23, 38), 1.5)
    np.testing.assert_allclose(grid.failure_map, authors, atol=1e-12)
    assert grid.failure_map[20, 40] == pytest.approx(0.25 + 0.5 * math.exp(-0.5 * (9 + 4) / 1.5**2))
    # penalised qualities clip at 0: the cell failed at scores 0.85 - failure, never below 0
    grid.add_failure(first), grid.add_failure(first)
    assert grid.selection_score()[20, 40] == pytest.approx(max(0.0, 0.85 - grid.failure_map[20, 40]))

    grid.reset()  # a new attempt: observations go, failures stay
    assert grid.failure_map[23, 38] > 0 and grid.observation_count.sum() == 0
    grid.reset(keep_failures=False)  # a new pile
    np.testing.assert_array_equal(grid.failure_map, 0.0)
    grid.add_failure(first)
    grid.clear_failures()
    np.testing.assert_array_equal(grid.failure_map, 0.0)


def test_the_mode_angle_rule_keeps_the_angle_most_views_saw_where_the_mean_averages_them():
    """Two views of one cell disagree: 300 observations at 10 degrees, 200 at 90. The authors' axial
    mean lies between (an angle neither saw); ``angle_rule="mode"`` keeps the bin that holds more."""
    grids = {rule: GridMap(GridSpec(), angle_rule=rule) for rule in ("axial_mean", "mode")}
    xs, ys = GridSpec().cell_centers_m()
    for grid in grids.values():
        _observe(grid, (xs[30], ys[30]), 0.85, times=300, angle=math.radians(10))
        _observe(grid, (xs[30], ys[30]), 0.85, times=200, angle=math.radians(90))
    mean, mode = (grids[rule].best_grasp().angle_rad for rule in ("axial_mean", "mode"))
    assert mode == pytest.approx(math.radians(15))  # bin 1 of 18 (10-20 deg): its centre
    assert math.radians(20) < mean < math.radians(80)  # between the two views' angles
    assert grids["mode"].best_grasp().quality == grids["axial_mean"].best_grasp().quality
    with pytest.raises(ValueError, match=r"map.angle_rule must be one of \['axial_mean', 'mode'\], got 'median'"):
        GridMap(GridSpec(), angle_rule="median")


def test_per_view_weighting_counts_each_view_once_per_cell_and_leaves_the_histograms_alone():
    """A low view puts 100 points into a cell (quality bin 0.95, width 4 cm), a high one 4 points
    (0.15, 8 cm). By pixels the low view decides; per view each is half of the cell's statistics."""
    grids = {w: GridMap(GridSpec(), view_weighting=w, min_observations=1) for w in ("pixels", "per_view")}
    xs, ys = GridSpec().cell_centers_m()
    for grid in grids.values():
        _observe(grid, (xs[30], ys[30]), 0.95, times=100, z=0.02, width=0.04)
        _observe(grid, (xs[30], ys[30]), 0.15, times=4, z=0.04, width=0.08)
    pixels, per_view = grids["pixels"].best_grasp(), grids["per_view"].best_grasp()
    assert pixels.quality == pytest.approx((100 * 0.95 + 4 * 0.15) / 104)
    assert per_view.quality == pytest.approx((0.95 + 0.15) / 2)
    assert per_view.width_m == pytest.approx(0.06) and per_view.center_xyz[2] == pytest.approx(0.03)
    assert pixels.width_m == pytest.approx((100 * 0.04 + 4 * 0.08) / 104)
    np.testing.assert_array_equal(grids["pixels"].entropy(), grids["per_view"].entropy())
    np.testing.assert_array_equal(grids["pixels"].observation_count, grids["per_view"].observation_count)
    score = grids["per_view"].selection_score()
    assert score[30, 30] == pytest.approx(0.55) and np.isinf(score[10, 10])
    grids["per_view"].reset()
    assert grids["per_view"].best_grasp() is None


def test_per_view_weighting_needs_the_observed_selection():
    with pytest.raises(ValueError, match=r"map.view_weighting='per_view' needs map.selection='observed', got selection='prior'"):
        GridMap(GridSpec(), view_weighting="per_view", selection="prior")
    with pytest.raises(ValueError, match=r"map.view_weighting must be one of \['pixels', 'per_view'\], got 'views'"):
        GridMap(GridSpec(), view_weighting="views")
