"""The grid map M (mvp_tasks.mapping.grid_map): counts, statistics, bad input, config; its
ranking, grasps and failure map are in test_grid_selection.py.

Exact: every expectation is worked out by hand from the points fed in.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mvp_tasks.mapping.grid_map import GridMap, GridSpec, axial_mean_rad, quality_entropy
from mvp_tasks.mapping.single_frame import SingleFrameGrasps

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"

# A 4 x 4 map of 5 mm cells over [-0.01, 0.01]^2, N_q = 4, N_phi = 3 (bins of pi/3).
SMALL = GridSpec(center_xy=(0.0, 0.0), size_m=0.02, cell_size_m=0.005, quality_bins=4,
                 angle_bins=3, prior_count=0.5)

# x, y, z, quality, angle, width -> (ix, iy), quality bin, angle bin
VALID = [
    (-0.0099, -0.0099, 0.010, 0.10, 0.1, 0.02),   # (0, 0), q bin 0, a bin 0
    (-0.0090, -0.0060, 0.020, 0.60, 2.0, 0.04),   # (0, 0), q bin 2, a bin 1
    (0.0012, -0.0051, 0.030, 1.00, 3.0, 0.06),    # (2, 0), q bin 3 (1.0 -> last), a bin 2
    (0.0012, -0.0051, 0.050, 0.99, -0.2, 0.03),   # (2, 0), q bin 3, a bin 2 (-0.2 -> pi - 0.2)
    (0.0074, 0.0099, 0.000, 0.30, math.pi / 2, 0.01),  # (3, 3), q bin 1, a bin 1
]
INVALID = [
    (math.nan, 0.0, 0.0, 0.5, 0.0, 0.01),   # NaN x
    (0.0100, 0.0, 0.0, 0.5, 0.0, 0.01),     # on the upper edge: outside
    (-0.0101, 0.0, 0.0, 0.5, 0.0, 0.01),    # left of the grid
    (0.0, 0.0101, 0.0, 0.5, 0.0, 0.01),     # above the grid
    (0.0, 0.0, 0.0, math.nan, 0.0, 0.01),   # NaN quality
    (0.0, 0.0, math.nan, 0.5, 0.0, 0.01),   # NaN depth
    (0.0, 0.0, 0.0, 0.5, math.inf, 0.01),   # infinite angle
    (0.0, 0.0, 0.0, 0.5, 0.0, math.nan),    # NaN width
]


def _arrays(rows):
    a = np.array(rows, dtype=np.float64)
    return a[:, :3], a[:, 3], a[:, 4], a[:, 5]


def test_grid_spec_geometry():
    spec = GridSpec()
    assert spec.cells == 68 and spec.shape == (68, 68)
    assert spec.origin_xy == pytest.approx((-0.17, -0.17))
    xs, ys = spec.cell_centers_m()
    assert xs[0] == pytest.approx(-0.1675) and ys[-1] == pytest.approx(0.1675)
    np.testing.assert_allclose(spec.quality_values(), (np.arange(10) + 0.5) / 10)
    np.testing.assert_allclose(spec.angle_values_rad(), np.radians(np.arange(5, 180, 10)))


def test_counts_match_hand_computed_bins():
    grid = GridMap(SMALL, edge_cells=0, outside_points="drop")
    ignored = grid.add_observation(*_arrays(VALID + INVALID))
    assert ignored == len(INVALID) == grid.ignored_points

    count = np.zeros((4, 4), dtype=np.int64)
    count[0, 0], count[2, 0], count[3, 3] = 2, 2, 1
    np.testing.assert_array_equal(grid.observation_count, count)

    joint = np.full((4, 4, 3, 4), 0.5)
    joint[0, 0, 0, 0] += 1
    joint[0, 0, 1, 2] += 1
    joint[2, 0, 2, 3] += 2
    joint[3, 3, 1, 1] += 1
    np.testing.assert_array_equal(grid.joint_counts, joint)

    quality = np.full((4, 4, 4), 1.5)  # prior 0.5 x 3 angle bins
    quality[0, 0, 0] += 1
    quality[0, 0, 2] += 1
    quality[2, 0, 3] += 2
    quality[3, 3, 1] += 1
    np.testing.assert_array_equal(grid.quality_counts, quality)

    width = grid.mean_width()
    assert width[0, 0] == pytest.approx(0.03) and width[2, 0] == pytest.approx(0.045)
    assert width[3, 3] == pytest.approx(0.01) and np.isnan(width[1, 1])
    height = grid.mean_height()
    assert height[0, 0] == pytest.approx(0.015) and height[2, 0] == pytest.approx(0.04)
    assert height[3, 3] == pytest.approx(0.0) and np.isnan(height[0, 3])

    # Mean quality over q, prior included: cell (0, 0) has q = [2.5, 1.5, 2.5, 1.5] over the
    # bin values [1/8, 3/8, 5/8, 7/8].
    mean = grid.mean_quality()
    assert mean[0, 0] == pytest.approx((2.5 * 0.125 + 1.5 * 0.375 + 2.5 * 0.625 + 1.5 * 0.875) / 8)
    assert mean[2, 0] == pytest.approx((1.5 * (0.125 + 0.375 + 0.625) + 3.5 * 0.875) / 8)
    assert mean[1, 2] == 0.0  # never observed


def test_updates_accumulate_and_reset_clears():
    grid = GridMap(SMALL, edge_cells=0, outside_points="drop")
    grid.add_observation(*_arrays(VALID))
    assert grid.add_observation(*_arrays(VALID + INVALID[:2])) == 2
    assert grid.ignored_points == 2
    assert grid.observation_count[2, 0] == 4
    assert grid.joint_counts[2, 0, 2, 3] == 0.5 + 4
    grid.reset()
    assert grid.ignored_points == 0
    np.testing.assert_array_equal(grid.observation_count, 0)
    np.testing.assert_array_equal(grid.joint_counts, 0.5)
    assert grid.best_grasp() is None


# float32(0.01) < 0.01: the point on the upper edge is inside in float32, so leave it out.
NOT_ON_EDGE = [row for row in INVALID if row[0] != 0.0100]


@pytest.mark.parametrize(
    "rows", [VALID, VALID + NOT_ON_EDGE, VALID[:2]], ids=["valid", "mixed", "in-range"]
)
def test_float32_image_shaped_input_bins_the_same(rows):
    pts, q, a, w = _arrays(rows)
    grid64 = GridMap(SMALL, edge_cells=0, outside_points="drop")
    ignored64 = grid64.add_observation(pts, q, a, w)
    grid32 = GridMap(SMALL, edge_cells=0, outside_points="drop")
    shape = (len(rows), 1)
    ignored32 = grid32.add_observation(
        pts.astype(np.float32).reshape(*shape, 3), q.astype(np.float32).reshape(shape),
        a.astype(np.float32).reshape(shape), w.astype(np.float32).reshape(shape),
    )
    assert ignored32 == ignored64
    np.testing.assert_array_equal(grid32.joint_counts, grid64.joint_counts)
    np.testing.assert_allclose(grid32.mean_height(), grid64.mean_height(), atol=1e-8)
    assert grid32.add_observation(np.zeros((0, 3)), [], [], []) == 0


def test_far_and_non_finite_points_are_ignored():
    """Huge, infinite and NaN coordinates must not wrap around into the grid."""
    grid = GridMap(SMALL, edge_cells=0, outside_points="drop")
    far = [1e7, -1e7, 2.0**32 * 0.005, 1e12, -1e12, 1e30, -1e30, math.inf, -math.inf, math.nan]
    pts = np.array([[v, 0.001, 0.0] for v in far] + [[0.001, v, 0.0] for v in far])
    n = len(pts)
    assert grid.add_observation(pts, np.full(n, 0.5), np.zeros(n), np.zeros(n)) == n
    np.testing.assert_array_equal(grid.observation_count, 0)
    # Out-of-range quality and angle are clipped / wrapped, not dropped.
    grid.add_observation(np.zeros((4, 3)), [-3.0, 7.0, 1e30, 0.5], [-1e-30, 10 * math.pi + 0.1,
                                                                    -math.pi, 3.0], np.zeros(4))
    counts = grid.joint_counts[2, 2] - 0.5
    assert counts[:, 0].sum() == 1 and counts[:, 3].sum() == 2  # q -3 -> bin 0; 7, 1e30 -> last
    assert counts[0].sum() == 2 and counts[2].sum() == 2  # 10 pi + 0.1, -pi -> bin 0; others 2


def test_entropy_single_bin_is_zero_without_prior():
    spec = GridSpec(size_m=0.02, cell_size_m=0.005, quality_bins=10, prior_count=0.0)
    grid = GridMap(spec, edge_cells=0, outside_points="drop")
    pts = np.tile([[0.001, 0.001, 0.0]], (7, 1))
    grid.add_observation(pts, np.full(7, 0.73), np.linspace(0, 3, 7), np.full(7, 0.02))
    h = grid.entropy()
    assert abs(h[2, 2]) < 1e-12
    # A cell never observed, with no prior, knows nothing: log N_q.
    assert h[0, 0] == pytest.approx(math.log(10), abs=1e-12)


def test_entropy_one_observation_per_bin_is_log_nq():
    spec = GridSpec(size_m=0.02, cell_size_m=0.005, quality_bins=10, prior_count=0.0)
    grid = GridMap(spec, edge_cells=0, outside_points="drop")
    q = (np.arange(10) + 0.5) / 10
    grid.add_observation(np.tile([[-0.004, 0.006, 0.0]], (10, 1)), q, np.zeros(10), np.zeros(10))
    assert grid.entropy()[1, 3] == pytest.approx(math.log(10), abs=1e-12)


def test_entropy_with_prior_by_hand():
    grid = GridMap(GridSpec(size_m=0.02, cell_size_m=0.005), edge_cells=0, outside_points="drop")  # N_q 10, N_phi 18
    grid.add_observation(np.tile([[0.0, 0.0, 0.0]], (3, 1)), [0.05] * 3, [0.0] * 3, [0.0] * 3)
    p = np.array([21.0] + [18.0] * 9) / 183.0
    h = grid.entropy()
    assert h[2, 2] == pytest.approx(-(p * np.log(p)).sum(), abs=1e-12)
    assert h[0, 0] == pytest.approx(math.log(10), abs=1e-12)  # the prior alone: uniform


def test_quality_entropy_matches_definition():
    rng = np.random.default_rng(3)
    counts = rng.integers(0, 9, size=(5, 6, 10)).astype(float)
    counts[0, 0] = 0.0
    counts[1, 1] = [0] * 9 + [4]
    p = counts / np.maximum(counts.sum(-1, keepdims=True), 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        direct = -np.nansum(np.where(p > 0, p * np.log(p), 0.0), axis=-1)
    direct[0, 0] = math.log(10)
    np.testing.assert_allclose(quality_entropy(counts), direct, atol=1e-12)


def _axial_distance_to(angle: float, target: float) -> float:
    d = (angle - target) % math.pi
    return min(d, math.pi - d)


def test_axial_mean_of_5_and_175_degrees_is_0_not_90():
    grid = GridMap(GridSpec(size_m=0.02, cell_size_m=0.005), edge_cells=0, min_observations=1, outside_points="drop")
    pts = np.tile([[0.0, 0.0, 0.01]], (2, 1))
    grid.add_observation(pts, [0.9, 0.9], np.radians([5.0, 175.0]), [0.02, 0.02])
    angle = grid.mean_angle()[2, 2]
    assert 0.0 <= angle < math.pi
    assert _axial_distance_to(angle, 0.0) < 1e-9
    assert _axial_distance_to(angle, math.pi / 2) > 1.5
    assert grid.best_grasp().angle_rad == pytest.approx(angle, abs=1e-12)


def test_axial_mean_is_quality_weighted():
    grid = GridMap(GridSpec(size_m=0.02, cell_size_m=0.005), edge_cells=0, outside_points="drop")
    pts = np.tile([[0.0, 0.0, 0.01]], (2, 1))
    grid.add_observation(pts, [0.95, 0.35], np.radians([5.0, 175.0]), [0.02, 0.02])
    # Bin centres: 5 and 175 deg; quality-bin values 0.95 and 0.35.
    s = 0.95 * math.sin(math.radians(10)) + 0.35 * math.sin(math.radians(350))
    c = 0.95 * math.cos(math.radians(10)) + 0.35 * math.cos(math.radians(350))
    assert grid.mean_angle()[2, 2] == pytest.approx(0.5 * math.atan2(s, c), abs=1e-12)
    assert grid.mean_angle()[0, 0] == 0.0  # never observed


def test_axial_mean_function():
    assert _axial_distance_to(float(axial_mean_rad(np.radians([5, 175]), [1, 1])), 0) < 1e-12
    assert float(axial_mean_rad(np.radians([80, 100]), [1, 1])) == pytest.approx(math.pi / 2)
    assert float(axial_mean_rad(np.radians([170, 30]), [3, 1])) == pytest.approx(
        0.5 * math.atan2(3 * math.sin(math.radians(340)) + math.sin(math.radians(60)),
                         3 * math.cos(math.radians(340)) + math.cos(math.radians(60))) % math.pi
    )


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"quality_bins": 0}, "quality_bins"),
        ({"angle_bins": -3}, "angle_bins"),
        ({"quality_bins": 2.5}, "quality_bins"),
        ({"cell_size_m": 0.007}, "cell_size_m"),
        ({"cell_size_m": 0.0}, "cell_size_m"),
        ({"size_m": -0.34}, "size_m"),
        ({"size_m": math.nan}, "size_m"),
        ({"prior_count": -1.0}, "prior_count"),
        ({"center_xy": (0.0,)}, "center_xy"),
        ({"center_xy": (0.0, math.inf)}, "center_xy"),
    ],
)
def test_bad_grid_spec_raises(kwargs, field):
    with pytest.raises(ValueError, match=field) as err:
        GridSpec(**kwargs)
    assert repr(next(iter(kwargs.values())))[:5] in str(err.value)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"edge_cells": 34}, "edge_cells"),
        ({"edge_cells": -1}, "edge_cells"),
        ({"selection": "max"}, "selection"),
        ({"min_observations": 0}, "min_observations"),
        ({"min_width_m": -0.001}, "min_width_m"),
        ({"failure_sigma_m": 0.0}, "failure_sigma_m"),
        ({"failure_decay": 1.5}, "failure_decay"),
    ],
)
def test_bad_grid_map_raises(kwargs, field):
    with pytest.raises(ValueError, match=field):
        GridMap(GridSpec(), **kwargs)


def test_bad_observation_raises():
    grid = GridMap(SMALL, edge_cells=0, outside_points="drop")
    pts, q, a, w = _arrays(VALID)
    with pytest.raises(ValueError, match=r"quality must have one value per point \(5\), got 4"):
        grid.add_observation(pts, q[:4], a, w)
    with pytest.raises(ValueError, match="angle_rad"):
        grid.add_observation(pts, q, a[:3], w)
    with pytest.raises(ValueError, match="width_m"):
        grid.add_observation(pts, q, a, np.append(w, 0.0))
    with pytest.raises(ValueError, match=r"points_xyz must be \(N, 3\)"):
        grid.add_observation(pts[:, :2], q, a, w)
    with pytest.raises(ValueError, match="add_failure"):
        grid.add_failure([0.0])
    np.testing.assert_array_equal(grid.observation_count, 0)  # nothing half-added


@pytest.mark.parametrize("path", sorted((CONF_DIR / "map").glob("*.yaml")), ids=lambda p: p.stem)
def test_map_config_composes_and_instantiates(path):
    from hydra import compose, initialize_config_dir
    from hydra.utils import instantiate

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base=None):
        cfg = compose(overrides=[f"+map={path.stem}"])
    grid = instantiate(cfg.map)
    assert isinstance(grid, SingleFrameGrasps if path.stem == "single_frame" else GridMap)
    if path.stem == "default":
        assert grid.shape == (68, 68)
        assert (grid.spec.quality_bins, grid.spec.angle_bins, grid.spec.prior_count) == (10, 18, 1.0)
        assert grid.spec.center_xy == (0.0, 0.0)


@pytest.mark.parametrize("outside_points", ["drop", "clip"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_grid_map_bins_as_the_np_unique_reference_does(seed, outside_points):
    """Frames of 90,000 points (NaN depth, points beyond the grid) against the authors' binning."""
    from grid_map_reference import ReferenceGridMap, check_same, synthetic_detection

    rng = np.random.default_rng(seed)
    spec = GridSpec()
    grid, ref = GridMap(spec, outside_points=outside_points), ReferenceGridMap(spec, clip=outside_points == "clip")
    for camera in ([0.01, -0.005, 0.35], [0.12, 0.1, 0.3], [-0.15, 0.0, 0.45]):  # the last two overhang the grid
        detection = synthetic_detection(rng, np.array(camera))
        grid.add_observation(*detection)
        ref.add_observation(*detection)
        check_same(grid, ref)
    np.testing.assert_allclose(np.nan_to_num(grid.mean_width()), ref.width_sum / np.maximum(ref.count, 1))


def test_clipped_outside_points_land_on_the_border():
    """outside_points="clip" (the authors' GridWorld.pos_to_cell): a finite point past the map is
    added to its nearest border cell; non-finite points are still dropped; "drop" ignores both."""
    pts = np.array([[1.0, 0.001, 0.0], [-1.0, -1.0, 0.0], [0.001, 1e30, 0.0], [math.inf, 0.0, 0.0],
                    [math.nan, 0.0, 0.0], [0.0, 0.0, math.nan], [0.001, 0.001, 0.0]])
    n = len(pts)
    dropped = GridMap(SMALL, edge_cells=0, outside_points="drop")
    assert dropped.add_observation(pts, np.full(n, 0.5), np.zeros(n), np.zeros(n)) == n - 1
    clipped = GridMap(SMALL, edge_cells=0, outside_points="clip")
    assert clipped.add_observation(pts, np.full(n, 0.5), np.zeros(n), np.zeros(n)) == 3
    count = clipped.observation_count
    cells = SMALL.cells
    inner = dropped.observation_count
    assert count.sum() == 4 and inner.sum() == 1
    assert count[cells - 1, cells // 2] == 1 + (inner[cells - 1, cells // 2])  # x past +edge
    assert count[0, 0] == 1                                                  # past both -edges
    assert count[:, cells - 1].sum() == 1                                    # y = 1e30
    with pytest.raises(ValueError, match="outside_points"):
        GridMap(SMALL, outside_points="wrap")
