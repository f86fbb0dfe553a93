"""The test oracle of ``GridMap``: a plain grid map that bins with ``np.unique`` rows, as the authors'
code does (dougsm/mvp_grasp, ``grasp_entropy_node.py``), and a synthetic detection to feed both.
``scripts/benchmarks/planning.py`` times ``GridMap`` against it."""

from __future__ import annotations

import math

import numpy as np

from mvp_tasks.mapping.grid_map import GridMap, GridSpec

CROP_PX = 300
CAMERA_XYZ = np.array([0.01, -0.005, 0.35])
VERTICAL_FOV_RAD = math.radians(58.0)
IMAGE_HEIGHT_PX = 480


def synthetic_detection(rng: np.random.Generator, camera_xyz=CAMERA_XYZ) -> tuple[np.ndarray, ...]:
    """World points (N, 3), quality, angle_rad, width_m of one 300 x 300 detection."""
    side_m = 2.0 * camera_xyz[2] * math.tan(0.5 * VERTICAL_FOV_RAD) * CROP_PX / IMAGE_HEIGHT_PX
    u = (np.arange(CROP_PX) + 0.5) / CROP_PX - 0.5
    gx, gy = np.meshgrid(camera_xyz[0] + u * side_m, camera_xyz[1] + u * side_m, indexing="ij")
    centers = rng.uniform(-0.12, 0.12, size=(20, 2))
    blobs = np.exp(
        -((gx[..., None] - centers[:, 0]) ** 2 + (gy[..., None] - centers[:, 1]) ** 2) / (2 * 0.02**2)
    )
    height = 0.06 * blobs.max(axis=-1)
    quality = np.clip(blobs.max(axis=-1) + rng.normal(0.0, 0.05, gx.shape), 0.0, 1.0)
    angle = rng.uniform(0.0, np.pi, gx.shape)
    width = rng.uniform(0.01, 0.08, gx.shape)
    height[rng.random(gx.shape) < 0.03] = np.nan
    points = np.stack([gx, gy, height], axis=-1).reshape(-1, 3)
    maps = (quality, angle, width)  # float32, as GraspMaps are
    return (points, *(m.reshape(-1).astype(np.float32) for m in maps))


class ReferenceGridMap:
    """A plain grid map that bins with ``np.unique`` rows, as the authors' code does; ``clip``: a
    finite point past the map goes to its nearest border cell (their ``pos_to_cell``)."""

    def __init__(self, spec: GridSpec, clip: bool = False) -> None:
        self.spec, self.clip = spec, clip
        n = spec.cells
        self.hist = np.full((n, n, spec.angle_bins, spec.quality_bins), spec.prior_count)
        self.count = np.zeros((n, n))
        self.width_sum = np.zeros((n, n))
        self.height_sum = np.zeros((n, n))

    def add_observation(self, points_xyz, quality, angle_rad, width_m) -> None:
        spec = self.spec
        x0, y0 = spec.origin_xy
        ix = np.floor((points_xyz[:, 0] - x0) / spec.cell_size_m)
        iy = np.floor((points_xyz[:, 1] - y0) / spec.cell_size_m)
        ok = np.isfinite(points_xyz).all(axis=1) & np.isfinite(quality)
        ok &= np.isfinite(angle_rad) & np.isfinite(width_m)
        if self.clip:
            ix, iy = np.clip(ix, 0, spec.cells - 1), np.clip(iy, 0, spec.cells - 1)
        ok &= (ix >= 0) & (ix < spec.cells) & (iy >= 0) & (iy < spec.cells)
        ix, iy = ix[ok].astype(int), iy[ok].astype(int)
        qb = np.clip((quality[ok] * spec.quality_bins).astype(int), 0, spec.quality_bins - 1)
        ab = (np.mod(angle_rad[ok], np.pi) / np.pi * spec.angle_bins).astype(int)
        ab = np.clip(ab, 0, spec.angle_bins - 1)
        rows, counts = np.unique(np.stack([ix, iy, ab, qb], axis=1), axis=0, return_counts=True)
        self.hist[rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3]] += counts
        cells, inverse, cell_counts = np.unique(
            np.stack([ix, iy], axis=1), axis=0, return_inverse=True, return_counts=True
        )
        inverse = inverse.reshape(-1)
        self.count[cells[:, 0], cells[:, 1]] += cell_counts
        for target, values in ((self.width_sum, width_m[ok]), (self.height_sum, points_xyz[ok, 2])):
            sums = np.zeros(len(cells))
            np.add.at(sums, inverse, values)
            target[cells[:, 0], cells[:, 1]] += sums


def check_same(grid: GridMap, ref: ReferenceGridMap) -> None:
    if not np.array_equal(grid.joint_counts, ref.hist):
        raise AssertionError("GridMap and the np.unique reference disagree on the joint histogram")
    if not np.array_equal(grid.observation_count, ref.count):
        raise AssertionError("GridMap and the np.unique reference disagree on the counts")
    if not np.allclose(np.nan_to_num(grid.mean_height()), ref.height_sum / np.maximum(ref.count, 1)):
        raise AssertionError("GridMap and the np.unique reference disagree on the heights")
