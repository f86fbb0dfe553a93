"""The MVP policy (mvp_tasks.planning.mvp): E[I], the exploration cost, gamma; and every
controller's bad parameters and configs. The baselines are in test_baselines.py."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mvp_tasks.interfaces import ViewpointPolicy
from mvp_tasks.mapping.grid_map import GridMap, GridSpec
from mvp_tasks.planning.baselines import FixedSpiralPolicy, NoExplorationPolicy, SingleViewPolicy
from mvp_tasks.planning.mvp import (
    DEFAULT_FOV_RAD,
    MVPPolicy,
    cost_height_factor,
    expected_information_gain,
    exploration_cost,
    footprint_width_m,
    reflected_information_gain,
)

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"


# ------------------------------------------------------------------------------------- E[I]
def _direct_information_gain(entropy, cell, sigma, half, border=0):
    """E[I] by the definition: a Gaussian-weighted mean over the map cells in the footprint
    (and not in the ``border`` outer rings; 0 where the footprint holds none)."""
    j, k = entropy.shape
    radius = math.floor(half / cell + 1e-9)
    out = np.zeros_like(entropy)
    for a in range(j):
        for b in range(k):
            num = den = 0.0
            for c in range(j):
                for d in range(k):
                    inner = border <= c < j - border and border <= d < k - border
                    if abs(a - c) <= radius and abs(b - d) <= radius and inner:
                        w = math.exp(-(((a - c) * cell) ** 2 + ((b - d) * cell) ** 2) / (2 * sigma**2))
                        num += w * entropy[c, d]
                        den += w
            out[a, b] = num / den if den > 0 else 0.0
    return out


def test_information_gain_equals_direct_weighted_sum():
    rng = np.random.default_rng(1)
    entropy = rng.uniform(0, math.log(10), size=(9, 7))
    fast = expected_information_gain(entropy, 0.01, 0.015, 0.035)
    np.testing.assert_allclose(fast, _direct_information_gain(entropy, 0.01, 0.015, 0.035), atol=1e-12)


def test_information_gain_leaves_out_the_map_border():
    rng = np.random.default_rng(3)
    entropy = rng.uniform(0, math.log(10), size=(9, 8))
    fast = expected_information_gain(entropy, 0.01, 0.015, 0.025, border_cells=2)
    np.testing.assert_allclose(fast, _direct_information_gain(entropy, 0.01, 0.015, 0.025, 2),
                               atol=1e-12)
    narrow = expected_information_gain(entropy, 0.01, 0.015, 0.015, border_cells=2)
    assert narrow[0, 0] == 0.0 and narrow[2, 2] > 0.0  # footprint +-1 cell: only border at [0, 0]
    entropy[:2] = 1e6  # the border's own entropy never counts
    np.testing.assert_array_equal(
        expected_information_gain(entropy, 0.01, 0.015, 0.025, border_cells=2), fast)
    rows, cols = np.array([1, 4]), np.array([0, 5, 7])
    np.testing.assert_allclose(
        expected_information_gain(entropy, 0.01, 0.015, 0.025, rows, cols, border_cells=2),
        fast[np.ix_(rows, cols)], atol=1e-12)
    for bad in (-1, 4, 1.5, True):
        with pytest.raises(ValueError, match=r"border_cells must be an integer in \[0, 3\]"):
            expected_information_gain(entropy, 0.01, 0.015, 0.025, border_cells=bad)


def test_mvp_information_gain_inside_leaves_out_the_map_edge_cells():
    grid = GridMap(GridSpec(size_m=0.05, cell_size_m=0.005), edge_cells=2)  # 10 x 10
    rng = np.random.default_rng(4)
    pts = np.column_stack([rng.uniform(-0.025, 0.025, (300, 2)), np.zeros(300)])
    grid.add_observation(pts, rng.random(300), rng.uniform(0, 3, 300), np.zeros(300))
    z, fov = 0.1, 0.2
    width = 2 * z * math.tan(0.5 * fov)
    policy = MVPPolicy(gamma=0.0, fov_rad=fov, information_border="inside")
    expected = _direct_information_gain(grid.entropy(), 0.005, width / 6, width / 2, 2)
    np.testing.assert_allclose(policy.information_gain(grid, z), expected, atol=1e-12)
    with pytest.raises(ValueError,
                       match=r"controller.information_border must be one of \['reflect', 'inside'\], got 'x'"):
        MVPPolicy(gamma=0.0, information_border="x")


def _authors_blur(entropy, sigma_cells):
    """The authors' E[I] written out: a separable Gaussian of sigma_cells, radius int(3 sigma + 0.5),
    normalised to sum 1, over the map with a reflecting (d c b a | a b c d) border."""
    radius = int(3 * sigma_cells + 0.5)
    k = np.exp(-0.5 * (np.arange(-radius, radius + 1) / sigma_cells) ** 2)
    k /= k.sum()
    padded = np.pad(entropy, radius, mode="symmetric")
    rows = np.array([[padded[i:i + 2 * radius + 1, j] @ k for j in range(padded.shape[1])]
                     for i in range(entropy.shape[0])])
    return np.array([[rows[i, j:j + 2 * radius + 1] @ k for j in range(entropy.shape[1])]
                     for i in range(entropy.shape[0])])


def test_mvp_information_gain_is_the_authors_reflected_blur_of_the_whole_map():
    grid = GridMap(GridSpec(size_m=0.05, cell_size_m=0.005), edge_cells=1)  # 10 x 10
    rng = np.random.default_rng(2)
    pts = np.column_stack([rng.uniform(-0.025, 0.025, (300, 2)), np.zeros(300)])
    grid.add_observation(pts, rng.random(300), rng.uniform(0, 3, 300), np.zeros(300))
    policy = MVPPolicy(gamma=0.0, fov_rad=0.2)  # information_border="reflect", the default
    z = 0.1
    assert footprint_width_m(z, 0.2) == pytest.approx(0.02 * math.tan(0.1) / 0.1)  # 4 whole cells: sigma 4 / 6
    expected = _authors_blur(grid.entropy(), 4 / 6)
    np.testing.assert_allclose(policy.information_gain(grid, z), expected, atol=1e-12)
    rows, cols = np.array([0, 3]), np.array([9, 1, 2])
    np.testing.assert_allclose(policy.information_gain(grid, z, rows, cols), expected[np.ix_(rows, cols)],
                               atol=1e-12)
    # a footprint of 3.9 cells counts 3 whole ones, as the authors' int() does
    np.testing.assert_allclose(reflected_information_gain(grid.entropy(), 0.005, 0.0195),
                               _authors_blur(grid.entropy(), 3 / 6), atol=1e-12)
    np.testing.assert_array_equal(reflected_information_gain(grid.entropy(), 0.005, 0.004), grid.entropy())
    assert DEFAULT_FOV_RAD == pytest.approx(2 * math.atan(math.tan(math.radians(29)) * 4 / 3))


def test_windowed_utility_is_the_block_of_the_full_map(patch_grid):
    policy = MVPPolicy(gamma=0.3)
    p = np.array([0.01, -0.02, 0.33])
    rows, cols = np.arange(10, 30), np.arange(25, 60)
    full = policy.utility(patch_grid, p)
    np.testing.assert_allclose(policy.utility(patch_grid, p, rows, cols), full[np.ix_(rows, cols)],
                               atol=1e-12)


def test_exploration_cost_by_hand():
    xs, ys = np.array([0.0, 0.15]), np.array([0.0, 0.3])
    best = np.array([0.0, 0.0])
    full = exploration_cost(xs, ys, best, 1.0, 0.15)
    np.testing.assert_allclose(full, [[0.0, 2.0], [1.0, math.sqrt(5)]])
    np.testing.assert_allclose(exploration_cost(xs, ys, best, 0.25, 0.15), 0.25 * full)
    np.testing.assert_array_equal(exploration_cost(xs, ys, None, 1.0, 0.15), 0.0)


@pytest.mark.parametrize("z, expected", [
    (0.55, 0.0),            # at the start: (0.15 / 0.15 + 0.01) clips to 1
    (0.50, 1 - (0.10 / 0.15 + 0.01)),
    (0.45, 1 - (0.05 / 0.15 + 0.01)),
    (0.40, 0.99),           # the ramp's foot, less the authors' 0.01
    (0.30, 1.0), (0.25, 1.0),
])
def test_cost_height_factor_is_the_authors_ramp(z, expected):
    """The authors' code: height_weight = clip((z - z2) / (z1 - z2) + 0.01, 0, 1), z1 = 0.55, z2 = 0.40,
    and the cost is scaled by 1 - height_weight."""
    assert cost_height_factor(z, 0.55, 0.15) == pytest.approx(expected, abs=1e-12)


def test_mvp_cost_ramp_at_given_heights():
    grid = GridMap(GridSpec())
    xs, ys = grid.spec.cell_centers_m()
    _observe_cell = np.array([[xs[20], ys[34], 0.0]] * 20)
    grid.add_observation(_observe_cell, np.full(20, 0.9), np.zeros(20), np.full(20, 0.02))
    policy = MVPPolicy(gamma=0.2, fov_rad=0.5)  # z_max 0.5, cost_ramp_m 0.15: full cost from 0.35 m down
    gain_only = MVPPolicy(gamma=0.0, fov_rad=0.5)
    best = grid.best_grasp().center_xyz[:2]
    dist = np.hypot(xs[:, None] - best[0], ys[None, :] - best[1])
    for z, factor in ((0.5, 0.0), (0.425, 1 - (0.075 / 0.15 + 0.01)), (0.35, 0.99), (0.25, 1.0)):
        p = np.array([0.0, 0.0, z])
        cost = (gain_only.utility(grid, p) - policy.utility(grid, p)) / 0.2
        np.testing.assert_allclose(cost, dist / 0.15 * factor, atol=1e-12)


# ------------------------------------------------------------------------------- gamma
@pytest.fixture(scope="module")
def patch_grid():
    """Observed 300 times everywhere at quality 0.35, except an unobserved (maximum entropy)
    patch at +x and one good cell at x = -0.07 (the best grasp): opposite directions."""
    grid = GridMap(GridSpec())
    xs, ys = grid.spec.cell_centers_m()
    x, y = np.meshgrid(xs, ys, indexing="ij")
    patch = (x > 0.05) & (x < 0.11) & (np.abs(y) < 0.03)
    best = (np.abs(x + 0.0725) < 1e-6) & (np.abs(y + 0.0025) < 1e-6)
    keep = ~patch
    pts = np.column_stack([x[keep], y[keep], np.zeros(keep.sum())])
    q = np.where(best, 0.95, 0.35)[keep]
    for _ in range(300):
        grid.add_observation(pts, q, np.full(q.size, 0.3), np.full(q.size, 0.04))
    assert grid.best_grasp().center_xyz[:2] == pytest.approx([-0.0725, -0.0025])
    return grid


def _heading_x(policy, grid, z):
    v = policy.command(grid, np.array([0.0, 0.0, z]))
    assert v is not None and np.linalg.norm(v) == pytest.approx(1.0, abs=1e-12)
    return v[0] / np.hypot(v[0], v[1])


@pytest.mark.parametrize("z", [0.49, 0.4, 0.3, 0.21])
def test_gamma_zero_heads_for_the_high_entropy_patch(patch_grid, z):
    assert _heading_x(MVPPolicy(gamma=0.0), patch_grid, z) > 0.95


@pytest.mark.parametrize("z", [0.45, 0.35, 0.21])
def test_large_gamma_heads_for_the_best_grasp(patch_grid, z):
    assert _heading_x(MVPPolicy(gamma=50.0), patch_grid, z) < -0.95


def test_near_z_min_the_cost_dominates(patch_grid):
    policy = MVPPolicy(gamma=0.3)
    assert _heading_x(policy, patch_grid, 0.49) > 0.95   # cost scaled by 0.03: explore
    assert _heading_x(policy, patch_grid, 0.21) < -0.95  # cost scaled by 0.97: exploit


def test_mvp_stops_within_half_a_step_of_z_min(patch_grid):
    policy = MVPPolicy(gamma=0.1)
    assert policy.command(patch_grid, np.array([0.0, 0.0, 0.2049])) is None
    assert policy.command(patch_grid, np.array([0.0, 0.0, 0.2051])) is not None


# --------------------------------------------------------------------- bad parameters
@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: MVPPolicy(gamma=-0.1), r"controller.gamma must be a finite number >= 0, got -0.1"),
        (lambda: MVPPolicy(gamma=math.nan), "gamma"),
        (lambda: MVPPolicy(0.1, z_max_m=0.2, z_min_m=0.2),
         r"controller.z_min_m must be below controller.z_max_m=0.2, got 0.2"),
        (lambda: MVPPolicy(0.1, z_max_m=0.3, z_min_m=0.4),
         r"controller.z_min_m must be below controller.z_max_m=0.3, got 0.4"),
        (lambda: MVPPolicy(0.1, fov_rad=0.0), r"fov_rad.*got 0.0"),
        (lambda: MVPPolicy(0.1, fov_rad=3.5), r"controller.fov_rad must be a number in \(0, 3.14159\) rad, got 3.5"),
        (lambda: MVPPolicy(0.1, window_m=-0.1), r"window_m.*got -0.1"),
        (lambda: MVPPolicy(0.1, distance_scale_m=0), r"distance_scale_m.*got 0"),
        (lambda: MVPPolicy(0.1, min_descent_share=-0.1), r"min_descent_share must be in \[0, 1\]"),
        (lambda: MVPPolicy(0.1, cost_ramp_m=0.0), r"cost_ramp_m.*got 0"),
        (lambda: MVPPolicy(0.1, speed_mps=0.0), "speed_mps"),
        (lambda: MVPPolicy(0.1, control_period_s=-1.0), "control_period_s"),
        (lambda: NoExplorationPolicy(z_max_m=0.2, z_min_m=0.5), "z_min_m"),
        (lambda: NoExplorationPolicy(window_m=0.0), "window_m"),
        (lambda: SingleViewPolicy(z_max_m=0.1), "z_min_m"),
        (lambda: FixedSpiralPolicy(0), r"n_views must be an integer >= 1, got 0"),
        (lambda: FixedSpiralPolicy(2.5), r"n_views .*got 2.5"),
        (lambda: FixedSpiralPolicy(25, radius_m=0.0), "radius_m"),
        (lambda: FixedSpiralPolicy(25, turns=-1.0), "turns"),
        (lambda: FixedSpiralPolicy(25, z_min_m=0.6), "z_min_m"),
    ],
)
def test_bad_parameters_raise(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_bad_positions_raise():
    policy = MVPPolicy(gamma=0.1)
    with pytest.raises(ValueError, match="camera_xyz"):
        policy.command(GridMap(GridSpec()), np.array([0.0, math.nan, 0.4]))
    with pytest.raises(ValueError, match="start_xyz"):
        policy.reset([0.0, 0.0])


# ----------------------------------------------------------------------------- configs
@pytest.mark.parametrize(
    "path", sorted((CONF_DIR / "controller").glob("*.yaml")), ids=lambda p: p.stem
)
def test_controller_config_composes_and_instantiates(path):
    from hydra import compose, initialize_config_dir
    from hydra.utils import instantiate

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        cfg = compose(config_name="config", overrides=[f"controller={path.stem}"])
    run_time = {"fov_rad": DEFAULT_FOV_RAD} if cfg.controller.get("fov_rad", 0) is None else {}
    policy = instantiate(cfg.controller, **run_time)  # fov_rad: null is filled in by the app
    assert isinstance(policy, ViewpointPolicy)
    expected = {
        "mvp": (MVPPolicy, {"gamma": 0.2, "fov_rad": DEFAULT_FOV_RAD, "cost_ramp_m": 0.15}),
        "single_view": (SingleViewPolicy, {}),
        "no_exploration": (NoExplorationPolicy, {}),
        "fixed_25": (FixedSpiralPolicy, {"n_views": 25}),
        "fixed_50": (FixedSpiralPolicy, {"n_views": 50}),
    }.get(path.stem)
    if expected is not None:
        cls, attrs = expected
        assert type(policy) is cls
        for key, value in attrs.items():
            assert getattr(policy, key) == pytest.approx(value)
        assert (policy.z_max_m, policy.z_min_m) == (0.5, 0.2)


@pytest.mark.parametrize("d, share, expected", [
    ((0.3, 0.4), 0.0, (0.3, 0.4, -math.sqrt(1 - 0.25))),       # the authors' law: v_z = -sqrt(1 - |d|^2)
    ((0.6, 0.8), 0.0, (0.6, 0.8, 0.0)),                        # |d| = 1: the authors' descent stops
    ((1.2, 1.6), 0.0, (0.6, 0.8, 0.0)),                        # |d| > 1 is cut to 1 first
    ((0.6, 0.8), 0.3, (0.6 * math.sqrt(0.91), 0.8 * math.sqrt(0.91), -0.3)),  # here: |v_z| >= 0.3
    ((0.3, 0.4), 0.3, (0.3, 0.4, -math.sqrt(0.75))),           # under the cap the two laws agree
])
def test_descent_law_at_given_offsets(d, share, expected):
    """Morrison et al.'s velocity: horizontal part (target - camera) / window, vertical part filling
    |v| = 1; ``min_descent_share`` caps the horizontal part at sqrt(1 - share^2)."""
    from mvp_tasks.planning.base import descending_velocity

    v = descending_velocity(np.array(d), math.sqrt(1.0 - share**2))
    np.testing.assert_allclose(v, expected, atol=1e-12)
